#!/usr/bin/python3
"""PIL lockstep throughput beside vcan lockstep's, in the same User-Mode Linux
boot (benchmark: prints figures; checks only that both runs did what they
report).

  pil_throughput.py --root DIR [--scalar fixed|float] [--duration S] [--target m4f|m3]
                    [--bridge slcand|slcanpty] [--rx-wait wfi|spin]

Runs `tools/run-pil SCENARIO --lockstep --compare-vcan`: the image under QEMU
over the serial path (USART -> pty -> UML ttyS1 -> the bridge -> vcan0), then,
in the same boot, hil-firmware on vcan0 against the same plant. Both plants'
metrics.json give timing.loop_periods_per_s (periods over the run loop's wall
time). Prints both rates, their ratio, and the serial path's share of a PIL
period's wall time, 1 - rate_pil / rate_vcan (QEMU, the USART model, the pty,
UML's serial line and the bridge: everything the vcan run does not have).
Prints the bridge, the image's wait and the load average beside the figures.
Checks: both runs exit 0, the same number of periods, and (fixed) the two
log.csv identical in the plant's columns.
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pil_test  # noqa: E402  (the checks, the plant's log columns)
from pil_test import check, plant_columns  # noqa: E402


def main():
    ap = pil_test.support.parser()
    ap.add_argument("--scalar", choices=("fixed", "float"), default="fixed")
    ap.add_argument("--duration", type=float, default=1.0)
    ap.add_argument("--scenario", default="scenarios/paper/example2_spsd.toml")
    ap.add_argument("--bridge", choices=("slcanpty", "slcand"),
                    help="tools/run-pil --bridge (default: run-pil's)")
    ap.add_argument("--rx-wait", choices=("wfi", "spin"),
                    help="tools/run-pil --rx-wait (default: run-pil's)")
    ap.add_argument("--target", choices=("m4f", "m3"), default="m4f")
    a = ap.parse_args()
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "pil")
        r = subprocess.run([os.path.join(a.root, "tools/run-pil"), os.path.join(a.root, a.scenario),
                            "--lockstep", "--scalar", a.scalar, "--duration", str(a.duration),
                            "--target", a.target, "--out", out, "--no-plot", "--quiet",
                            "--compare-vcan"] + pil_test.bridge_args(a),
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        check(r.returncode == 0, f"run-pil --compare-vcan exits 0 (got {r.returncode})")
        vcan = os.path.join(out, "vcan")
        codes = {}
        if os.path.isfile(os.path.join(vcan, "exit_codes")):
            for line in open(os.path.join(vcan, "exit_codes")):
                k, _, v = line.strip().partition("=")
                codes[k] = v
        check(codes.get("vcan_plant") == "0" and codes.get("vcan_firmware") == "0",
              f"vcan lockstep run in the same boot exits 0 ({codes})")
        if pil_test.TALLY.failures:
            print(r.stdout[-3000:])
            return 1
        with open(os.path.join(out, "metrics.json")) as f:
            pil = json.load(f)["timing"]
        with open(os.path.join(vcan, "metrics.json")) as f:
            ref = json.load(f)["timing"]
        p_rate, v_rate = pil["loop_periods_per_s"], ref["loop_periods_per_s"]
        p_rows = plant_columns(os.path.join(out, "log.csv"))
        v_rows = plant_columns(os.path.join(vcan, "log.csv"))
        check(len(p_rows) == len(v_rows) > 1, f"same periods ({len(p_rows) - 1} and {len(v_rows) - 1})")
        if a.scalar == "fixed":
            check(p_rows == v_rows, "PIL and vcan log.csv identical (plant columns)")
        print(f"figure pil_lockstep_periods_per_s {p_rate:.1f} ({a.target} {a.scalar}, "
              f"{pil_test.bridge_label(out)}, {pil['loop_wall_s']:.2f} s wall, "
              f"load average before {load_before:.2f}, after {os.getloadavg()[0]:.2f})")
        print(f"figure vcan_lockstep_periods_per_s {v_rate:.1f} (hil-firmware {a.scalar}, same boot, "
              f"{ref['loop_wall_s']:.2f} s wall)")
        if v_rate > 0 and p_rate > 0:
            print(f"figure vcan_over_pil_throughput {v_rate / p_rate:.1f}x")
            print(f"figure serial_path_share_of_pil_period {1 - p_rate / v_rate:.3f} "
                  f"({1e3 / p_rate:.2f} ms per PIL period, {1e3 / v_rate:.2f} ms per vcan period)")
    return pil_test.summary()


if __name__ == "__main__":
    sys.exit(main())
