#!/usr/bin/env bash
# The MCAP writer against an independent reader (@mcap/core, npm): a 60 s
# Example 2 run (hil-sim: log.csv bit-identical to the lockstep run's) as
# MCAP in zstd, lz4 and none: every channel, schema and message count as
# written, /plant/log's values equal log.csv's exactly, summary and indexes
# present; then the file cut mid-way (as a writer killed with -9 leaves it):
# a streaming reader gets every message of the complete chunks before the cut,
# and hil-mcap-recover rewrites it into a file the indexed reader opens.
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
# A bus record (a 2 s lockstep run over the in-memory bus, logged as candump
# -L, plus a frame no message of the catalogue has) and firmware steps beside
# it: /can/frames, one decoded channel per message, /firmware/step.
"$build/tests/replay/make_replay_log" "$src/scenarios/paper/example2_spsd.toml" "$work/run/candump.log" 2
echo '(1700000009.000000) vcan0 7F0#2801' >> "$work/run/candump.log"
frames=$(wc -l < "$work/run/candump.log")
states=$(grep -c ' 010#' "$work/run/candump.log")
commands=$(grep -c ' 020#' "$work/run/candump.log")
printf 'step,u_Nm,safe\n0,1.5,0\n1,2.5,0\n2,3.5,1\n' > "$work/run/firmware.csv"
for c in zstd lz4 none; do
  "$build/bin/hil-to-mcap" "$work/run" --compression $c --out "$work/$c.mcap" >/dev/null
  out=$(node "$reader" indexed "$work/$c.mcap" "$work/run")
  echo "$c: $out"
  grep -q "\"rows_equal\":$rows" <<< "$out" || { echo "FAIL: $c: rows" >&2; exit 1; }
  grep -Eq "\"/can/frames\":$frames[,}]" <<< "$out" && grep -q '"/firmware/step":3' <<< "$out" &&
    grep -Eq "\"/can/State\":$states[,}]" <<< "$out" && grep -Eq "\"/can/Command\":$commands[,}]" <<< "$out" &&
    grep -q '"decoded_crc_bad":0' <<< "$out" ||
    { echo "FAIL: $c: frame, decoded or firmware counts ($frames frames, $states States, $commands Commands)" >&2; exit 1; }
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
# hil-mcap-recover rewrites the cut file whole: the indexed reader (summary,
# chunk indexes) gets the same messages, and the statistics agree.
"$build/bin/hil-mcap-recover" "$work/cut.mcap" --out "$work/recovered.mcap"
rec=$(node "$reader" count "$work/recovered.mcap")
echo "recovered: $rec"
grep -q "\"messages\":$n,\"statistics\":$n," <<< "$rec" ||
  { echo "FAIL: the recovered file does not hold the $n messages" >&2; exit 1; }
head -c 100 /etc/os-release > "$work/not.mcap"
set +e
"$build/bin/hil-mcap-recover" "$work/not.mcap" 2>/dev/null; rc=$?
set -e
[[ $rc -eq 2 ]] || { echo "FAIL: a file that is not MCAP: exit $rc" >&2; exit 1; }
