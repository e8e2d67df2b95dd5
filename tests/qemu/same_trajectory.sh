#!/usr/bin/env bash
# Two SIL images (the M4F's and the M3's) print the same trajectory and figures.
#   same_trajectory.sh IMAGE_A IMAGE_B [IMAGE-ARG...]
# Runs both under tools/run-qemu --icount with the arguments and compares
# their output except the instruction counts and stack lines (which differ by
# core): soft-float on the M3 rounds as the M4F's FPU does (IEEE single, no
# fused multiply-add either side), and the fixed law is integer arithmetic.
set -uo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
a=$1 b=$2
shift 2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for image in "$a" "$b"; do
  n=$([[ $image == "$a" ]] && echo a || echo b)
  "$root/tools/run-qemu" --icount --timeout 600 "$image" "$@" >"$out/$n.full" || {
    echo "same_trajectory: $image exited with status $?" >&2; tail -5 "$out/$n.full" >&2; exit 1; }
  grep -v -e '^cost ' -e '^\[hil\] stack' -e '^# hil-mcu-sil' "$out/$n.full" >"$out/$n.txt"
done
rows=$(grep -c '^[0-9]' "$out/a.txt")
if [[ $rows -lt 10 ]] || ! diff -q "$out/a.txt" "$out/b.txt" >/dev/null; then
  echo "same_trajectory: outputs differ or too short ($rows rows):" >&2
  diff "$out/a.txt" "$out/b.txt" | head -10 >&2
  exit 1
fi
echo "same_trajectory: $(basename "$a") and $(basename "$b"): $rows rows and every figure identical"
