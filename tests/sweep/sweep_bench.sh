#!/usr/bin/env bash
# The in-process pool's speed-up: one sweep with 1 worker, then with 2 (and
# more when the machine has them); prints wall times, the speed-up and the
# load average before each; fails only if the tables differ (a speed-up on a
# shared VM is a figure to read, not a gate: docs/sweep.md has the measured
# acceptance run).
#   tests/sweep/sweep_bench.sh BUILD/bin/hil-sweep SPEC.toml [WORKERS...]
set -euo pipefail
bin=$1
spec=$2
shift 2
workers=("$@")
[[ ${#workers[@]} -gt 0 ]] || workers=(1 2)
tmp=$(mktemp -d /tmp/sweep-bench.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
declare -A wall
for w in "${workers[@]}"; do
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  t0=$(date +%s.%N)
  "$bin" "$spec" --out "$tmp/w$w" --workers "$w" --quiet >"$tmp/w$w.out"
  t1=$(date +%s.%N)
  wall[$w]=$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')
  busy=$(sed -n 's/.* \([0-9.]*\) cores busy.*/\1/p' "$tmp/w$w.out")
  printf 'sweep_bench: %d worker(s): %.2f s wall, %s cores busy on average (load before: %s)\n' \
    "$w" "${wall[$w]}" "$busy" "$load"
done
first=${workers[0]}
for w in "${workers[@]:1}"; do
  cmp "$tmp/w$first/sweep.csv" "$tmp/w$w/sweep.csv" ||
    { echo "sweep_bench: FAIL: the tables of $first and $w workers differ"; exit 1; }
  printf 'sweep_bench: speed-up %d -> %d workers: %.2fx (%d cores)\n' "$first" "$w" \
    "$(awk -v a="${wall[$first]}" -v b="${wall[$w]}" 'BEGIN { print a / b }')" "$(nproc)"
done
echo "sweep_bench: $(($(wc -l <"$tmp/w$first/sweep.csv") - 1)) runs; tables identical for ${workers[*]} workers"
