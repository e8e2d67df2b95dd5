#!/usr/bin/env bash
# The MCAP writer against an independent reader (@mcap/core, npm): a 60 s
# Example 2 run (hil-sim: log.csv bit-identical to the lockstep run's) as
# MCAP in zstd, lz4 and none: every channel, schema and message count as
# written, /plant/log's values equal log.csv's exactly, summary and indexes
# present; then the file cut mid-way (as a writer killed with -9 leaves it):
# a streaming reader gets every message of the complete chunks before the cut.
#   mcap_read_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
command -v node >/dev/null || { echo "SKIP: no node (tools/setup installs it)"; exit 77; }
[[ -d $src/tools/web/node_modules/@mcap/core ]] || { echo "FAIL: tools/web/node_modules missing: run tools/setup" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
reader=$src/tests/mcap/read_mcap.mjs
"$build/bin/hil-sim" "$src/scenarios/paper/example2_spsd.toml" --quiet --out "$work/run" >/dev/null
rows=$(($(wc -l < "$work/run/log.csv") - 1))
# A bus record and firmware steps beside it: /can/frames and /firmware/step.
printf '(1797614380.353074) vcan0 110#7500000000000003\n(1797614380.354074) vcan0 120#2801\n' \
  > "$work/run/candump.log"
printf 'step,u_Nm,safe\n0,1.5,0\n1,2.5,0\n2,3.5,1\n' > "$work/run/firmware.csv"
for c in zstd lz4 none; do
  "$build/bin/hil-to-mcap" "$work/run" --compression $c --out "$work/$c.mcap" >/dev/null
  out=$(node "$reader" indexed "$work/$c.mcap" "$work/run")
  echo "$c: $out"
  grep -q "\"rows_equal\":$rows" <<< "$out" || { echo "FAIL: $c: rows" >&2; exit 1; }
  grep -q '"/can/frames":2' <<< "$out" && grep -q '"/firmware/step":3' <<< "$out" ||
    { echo "FAIL: $c: /can/frames or /firmware/step counts" >&2; exit 1; }
done
# Cut at 40 %: the messages read are those of the whole chunks before the
# cut, in order, none after it (the chunk size decides how many).
size=$(stat -c %s "$work/zstd.mcap")
head -c $((size * 4 / 10)) "$work/zstd.mcap" > "$work/cut.mcap"
cut=$(node "$reader" stream "$work/cut.mcap")
full=$(node "$reader" stream "$work/zstd.mcap")
echo "full: $full"
echo "cut:  $cut"
n=$(sed -E 's/.*"messages":([0-9]+).*/\1/' <<< "$cut")
grep -q '"footer":true' <<< "$full" || { echo "FAIL: the full file has no footer" >&2; exit 1; }
grep -q '"footer":false' <<< "$cut" || { echo "FAIL: the cut file reads a footer" >&2; exit 1; }
(( n > rows / 4 && n < rows / 2 )) || { echo "FAIL: $n of $rows messages from a file cut at 40 %" >&2; exit 1; }
echo "ok: a file cut at 40 % gives $n of $rows messages, all before the cut"
