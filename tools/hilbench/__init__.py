"""hilbench: the Python side of the bench's tools, one package.

Modules:
  codec           the CAN protocol: message table from hil_bench.dbc, scaling, CRC-8,
                  E2E counter and checker, candump/cansend text, frame bits (bus load)
  decode_candump  tools/decode-candump: a candump -L log decoded and checked per frame
  fault_frame     tools/fault-frame: a FaultInject frame for cansend (counter advancing)
  fault_hook      tools/internal/fault-hook: run-hil's --fault-at / --fault-inbox, live
                  FaultInject frames sent inside the run's boot
  plotting        tools/plot: figures of run, sweep and timing directories
  hil_report      tools/internal/hil-report: finishes a HIL run directory
  timing_check    tools/internal/timing-check: timing figures and CI gates of a run
  realtime_report tools/realtime-report: a real-time run's table, margin, claims and gates
  realtime_margin its margin against the design check's edge, claims and period accounting
  demo_report     tools/internal/demo-report: the end of tools/demo (checks, table, figures)
  compare_sil     tools/internal/compare-sil: an on-target SIL run against a host run
  results         tools/results: docs/results.md from the JSON runs leave behind (inputs);
  results_page    its page and JSON text; results_sizes: tools/size-report --json

The commands are thin entries (tools/NAME, tools/internal/NAME) that put tools/ on
sys.path and call the module's main(); all run with Debian's /usr/bin/python3.
"""
