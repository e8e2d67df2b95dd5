#!/usr/bin/env bash
# CTest timing_vcan_realtime_1khz (label vcan; runs inside UML via tools/internal/ctest-vcan):
# hil-firmware + hil-plant --realtime --rt at 1 kHz for 30 s (Example 2 SP-SD, >= 10^4 loop
# periods) with cyclictest -m -p 80 -i 1000 concurrently in the same boot, then the gates
# of tools/internal/timing-check --check (docs/timing.md). Figures and maxima are printed.
#   timing_vcan_test.sh SOURCE_DIR BIN_DIR OUT_DIR
set -euo pipefail
src=$1 bin=$2 out=$3
if ! ip link show vcan0 >/dev/null 2>&1; then
  echo "timing_vcan_test: no vcan0 here: run it with tools/internal/ctest-vcan BUILD_DIR (docs/vcan.md)" >&2
  exit 1
fi
command -v cyclictest >/dev/null || { echo "timing_vcan_test: cyclictest missing (rt-tests)" >&2; exit 1; }
mkdir -p "$out"
HIL_BIN=$bin exec "$src/tools/bench-loop" --ci --no-plot --duration 30 --out "$out"
