#!/usr/bin/python3
"""tools/internal/fault-hook without a bus (CTest label `unit`): --fault-at requests are
checked (time, fault-frame arguments), frames are sent at the first heartbeat at or past
T in time order, each with a counter that differs from the last FaultInject on the bus
(also a frame appended to the inbox that repeats it), inbox lines are read only once
complete and again from the start after a truncation, bad lines are refused.

  live_fault_unit_test.py --root SOURCE_DIR

Exit: 0 pass, 1 fail (the message says what).
"""
import os
import struct
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from support import Tally, parser  # noqa: E402


class FakeSocket:
    def __init__(self):
        self.frames = []

    def send(self, raw):
        can_id, dlc, data = struct.unpack("=IB3x8s", raw)
        self.frames.append((can_id, data[:dlc]))


def hook_without_bus(fault_hook, codec, requests=(), inbox=None):
    """A Hook whose socket is FakeSocket, on node 0 at 1 kHz (as after a RunControl start)."""
    h = fault_hook.Hook.__new__(fault_hook.Hook)
    h.sock, h.dbc, h.iface = FakeSocket(), codec.Dbc(), "vcan0"
    h.pending, h.inbox, h.inbox_offset = sorted(requests), inbox, 0
    h.node, h.period_s, h.step, h.stopped = 0, 1e-3, 0, False
    h.last_counter, h.sent, h.refused = {}, [], []
    return h


def check_requests(t, fault_hook):
    for text, ok in (("3:0.5", True), ("6:--clear", True), ("4:--loss 0.2", True),
                     ("0:0.5 --node 3", True), ("3", False), ("-1:0.5", False),
                     ("inf:0.5", False), ("x:0.5", False), ("3:1.5", False), ("3:", False),
                     ("3:--loss 2", False), ("3:0.5 --clear", False), ("10:0.5", False),
                     ("3:--help", False)):
        try:
            fault_hook.parse_at(text, duration_s=10.0)
            got = True
        except fault_hook.RequestError:
            got = False
        t.check(got == ok, f"--fault-at '{text}' {'accepted' if ok else 'refused'}")


def check_timed_sends(t, fault_hook, codec):
    h = hook_without_bus(fault_hook, codec, [(6.0, "--clear"), (3.0, "0.5")])
    for step in (2900, 2999):
        h.step = step
        h.fire_due()
    t.check(not h.sock.frames, "nothing sent before run time 3 s")
    h.step = 3000
    h.fire_due()
    h.step = 6100
    h.fire_due()
    modes = [codec.decode(h.dbc, i, d)[2]["Mode"] for i, d in h.sock.frames]
    t.check(modes == [1, 0] and [s["plant_step"] for s in h.sent] == [3000, 6100],
            f"Δ := 0.5 at step 3000, then --clear at the heartbeat past 6 s ({h.sent})")
    counters = [d[1] & 0x0F for _, d in h.sock.frames]
    t.check(counters[0] != counters[1], f"the two frames carry different counters {counters}")


def check_counters(t, fault_hook, codec, fault_frame):
    h = hook_without_bus(fault_hook, codec)
    # The next counter from the file is 5; the bus last carried 5 (another sender): skip it.
    fault_frame.take_counter(4)
    h.last_counter[0] = 5
    h.send("fault-at", "0:0.5", fault_frame.parse(["0.5"]))
    t.check(h.sock.frames[-1][1][1] & 0x0F == 6,
            "a counter equal to the last FaultInject on the bus is skipped")
    # An inbox frame that repeats the bus's last counter goes out re-countered, same request.
    text = fault_frame.build(None, 0, 6)
    h.send("inbox", text, text)
    can_id, data = h.sock.frames[-1]
    _, status, v = codec.decode(h.dbc, can_id, data)
    t.check(status == "ok" and v["Mode"] == 0 and data[1] & 0x0F != 6,
            f"an inbox --clear frame repeating counter 6 is sent as a --clear with another "
            f"counter ({codec.cansend_text(can_id, data)})")
    fresh = fault_frame.build(0.7, 0, (data[1] + 1) & 0x0F)
    h.send("inbox", fresh, fresh)
    t.check(h.sent[-1]["frame"] == fresh, "an inbox frame with a new counter is sent as it is")


def check_inbox(t, fault_hook, codec, work):
    path = os.path.join(work, "inbox")
    h = hook_without_bus(fault_hook, codec, inbox=path)
    with open(path, "w") as f:
        f.write("0.5\n--cle")
    t.check(h.inbox_lines() == ["0.5"], "a complete line is read, a partial one waits")
    with open(path, "a") as f:
        f.write("ar\n")
    t.check(h.inbox_lines() == ["--clear"] and h.inbox_lines() == [],
            "the rest is read once complete, and once only")
    with open(path, "w") as f:
        f.write("1.5\n")
    t.check(h.inbox_lines() == ["1.5"], "after a truncation the file is read from its start")
    h.read_inbox()  # nothing new: no frame
    with open(path, "a") as f:
        f.write("0.9x\n100#E41088130000\n030#00\n--loss 0.2\n")
    h.read_inbox()
    t.check([r["line"] for r in h.refused] == ["0.9x", "100#E41088130000", "030#00"] and
            [s["request"] for s in h.sent] == ["--loss 0.2"],
            f"bad lines refused ({h.refused}), the good one sent")


def main():
    a = parser(__doc__.split("\n")[0]).parse_args()
    sys.path.insert(0, os.path.join(a.root, "tools"))
    from hilbench import codec, fault_frame, fault_hook
    t = Tally()
    with tempfile.TemporaryDirectory(prefix="live_fault_unit.") as work:
        os.environ["HIL_FAULT_COUNTER_FILE"] = os.path.join(work, "counter")
        check_requests(t, fault_hook)
        check_timed_sends(t, fault_hook, codec)
        check_counters(t, fault_hook, codec, fault_frame)
        check_inbox(t, fault_hook, codec, work)
    return t.exit_status()


if __name__ == "__main__":
    sys.exit(main())
