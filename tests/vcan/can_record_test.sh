#!/usr/bin/env bash
# tools/internal/can-record keeps recording through vcan0 going down and up
# (plain candump stops at the first ENETDOWN): a frame sent before the outage
# and one sent after it are both in the record, the restart is reported, and
# SIGTERM ends the recorder with 0. Needs vcan0 and root (ip link set).
#   can_record_test.sh SOURCE_DIR
set -u
rec=$1/tools/internal/can-record
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; echo "--- record:" >&2; cat "$work/rec.log" >&2; cat "$work/rec.err" >&2; exit 1; }
"$rec" vcan0 "$work/rec.log" 2> "$work/rec.err" &
pid=$!
# Wait (up to 10 s: a loaded VM) for candump to run and open its socket.
for _ in $(seq 1 100); do pgrep -f "candump -L -r 16777216 vcan0" >/dev/null && break; sleep 0.1; done
sleep 1
cansend vcan0 123#0102 || fail "cansend before the outage"
sleep 0.3
ip link set vcan0 down || fail "ip link set vcan0 down"
sleep 0.5
ip link set vcan0 up || fail "ip link set vcan0 up"
# Wait (up to 10 s: a loaded VM) for the recorder to report its restart, and
# for the new candump to open its socket.
for _ in $(seq 1 100); do grep -q "restart" "$work/rec.err" && break; sleep 0.1; done
sleep 1
cansend vcan0 124#0304 || fail "cansend after the outage"
sleep 0.5
kill -TERM "$pid"
wait "$pid"
rc=$?
[[ $rc -eq 0 ]] || fail "can-record exited $rc on SIGTERM"
grep -q " 123#0102$" "$work/rec.log" || fail "the frame before the outage is not recorded"
grep -q " 124#0304$" "$work/rec.log" || fail "the frame after the outage is not recorded"
grep -q "restart 1" "$work/rec.err" || fail "the restart is not reported"
kill -0 "$pid" 2>/dev/null && fail "can-record still running"
pgrep -f "candump -L -r 16777216 vcan0" >/dev/null && fail "a candump is left running"
echo "can-record: both frames recorded across vcan0 down/up; $(wc -l < "$work/rec.log") frames"
