#!/usr/bin/env bash
# The on-target SIL image against the host's double build on one scenario.
#   sil_vs_host.sh HIL_SIM SCENARIO IMAGE OUT_DIR [compare-sil options...]
# Runs hil-sim (double, rows every 10 ms) and the image under QEMU with
# -icount shift=0, keeps both outputs in OUT_DIR, and compares them with
# tools/internal/compare-sil.
set -uo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
hil_sim=$1 scenario=$2 image=$3 out=$4
shift 4
mkdir -p "$out"
"$hil_sim" "$scenario" --scalar double --log-rate 100 --out "$out/host" --quiet || {
  echo "sil_vs_host: hil-sim failed" >&2; exit 1; }
"$root/tools/run-qemu" --icount --timeout 900 "$image" >"$out/mcu.txt"
status=$?
tail -12 "$out/mcu.txt"
if [[ $status -ne 0 ]]; then
  echo "sil_vs_host: image exited with status $status (output in $out/mcu.txt)" >&2
  exit 1
fi
"$root/tools/internal/compare-sil" "$out/mcu.txt" "$out/host" --label "$(basename "$image" .elf)" "$@"
