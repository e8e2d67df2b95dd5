"""fault-frame: build a FaultInject frame for cansend (live loss of effectiveness).

    tools/fault-frame DELTA [--node N] [--counter C]     set Δ = DELTA in (0, 1]
    tools/fault-frame --loss SHARE [--node N] [--counter C]
                                                         drop State and Command frames at
                                                         random at SHARE in [0, 1] (seeded
                                                         as [fault.bus]; 0 = no loss)
    tools/fault-frame --clear [--node N] [--counter C]   back to the scenario (Δ schedule,
                                                         [fault.bus] loss share)

Prints the cansend argument of the frame. On a host whose kernel has CAN and runs the
bench's vcan0 itself:  cansend vcan0 $(tools/fault-frame 0.5)
A run inside User-Mode Linux (tools/vcan exec, the usual case here) has its own vcan0,
which a cansend on the host cannot reach: give the faults to the run instead,
tools/run-hil SCENARIO --fault-at 3:0.5 --fault-at 6:--clear, or append this tool's
output to the run's --fault-inbox file (docs/protocol.md, "Live, by CAN frame").

The frame is built by hilbench.codec as the C++ encoder builds it (Δ rounded to
the 1e-4 LSB; --clear sends mode 0 with Δ 1.0 and loss 0, as FaultInjectMsg does), with the
E2E CRC-8 over the implicit data id and a 4-bit rolling counter. The plant ignores a
frame whose counter repeats the previous one, so without --counter each call takes the
next counter (mod 16) after the last one this user's calls printed, kept in the file
$HIL_FAULT_COUNTER_FILE (default ${XDG_RUNTIME_DIR:-/tmp}/hil-fault-frame.UID.counter);
--counter C uses C and records it, so the next call follows it. (The code of
tools/fault-frame.)
"""
import argparse
import fcntl
import os

from . import codec

MODE_FOLLOW_SCHEDULE = 0
MODE_OVERRIDE_DELTA = 1
MODE_OVERRIDE_LINK_LOSS = 2


def build(delta, node=0, counter=0, dbc=None, loss=None):
    """The cansend text of a FaultInject frame: Δ := delta, loss share := loss, or
    clear (both None)."""
    msg = (dbc or codec.Dbc()).message("FaultInject")
    # Unused fields carry their neutral values (Δ 1.0, loss 0), so that the frame is valid.
    if loss is not None:
        values = {"Mode": MODE_OVERRIDE_LINK_LOSS, "Delta": 1.0, "LossShare": loss}
    elif delta is None:
        values = {"Mode": MODE_FOLLOW_SCHEDULE, "Delta": 1.0, "LossShare": 0.0}
    else:
        values = {"Mode": MODE_OVERRIDE_DELTA, "Delta": delta, "LossShare": 0.0}
    can_id, data, status = codec.encode(msg, values, node, counter)
    if status != "ok":
        what = f"loss share {loss} is not in [0, 1]" if loss is not None else \
            f"Δ = {delta} is not in (0, 1]"
        raise ValueError(f"{what} at the 1e-4 LSB ({status})")
    return codec.cansend_text(can_id, data)


def counter_file():
    """The file that keeps the last counter printed (see the module text)."""
    base = os.environ.get("XDG_RUNTIME_DIR") or "/tmp"
    return os.environ.get("HIL_FAULT_COUNTER_FILE") or \
        os.path.join(base, f"hil-fault-frame.{os.getuid()}.counter")


def take_counter(given=None, path=None):
    """The counter of this frame: `given`, else the one after the last recorded (0 when
    none); records it. Under an exclusive lock, so concurrent calls get distinct counters."""
    path = path or counter_file()
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        text = os.read(fd, 16).decode("ascii", "replace").strip()
        last = int(text) if text.isdigit() else None
        counter = given if given is not None else \
            (0 if last is None else codec.next_counter(last % 16))
        os.lseek(fd, 0, os.SEEK_SET)
        os.ftruncate(fd, 0)
        os.write(fd, f"{counter}\n".encode())
        return counter
    finally:
        os.close(fd)


def parser():
    p = argparse.ArgumentParser(
        prog="tools/fault-frame", formatter_class=argparse.RawDescriptionHelpFormatter,
        description=__doc__.split("\n", 1)[1].rsplit("(The code of", 1)[0],
        epilog="exit codes: 0 the frame printed, 2 bad arguments (the message says which)")
    p.add_argument("delta", nargs="?", type=float, metavar="DELTA",
                   help="override the loss of effectiveness: Δ := DELTA in (0, 1]")
    p.add_argument("--clear", action="store_true",
                   help="back to the scenario (its Δ schedule and [fault.bus] loss share)")
    p.add_argument("--loss", type=float, metavar="SHARE",
                   help="override the link loss share: drop State/Command frames at SHARE in [0, 1]")
    p.add_argument("--node", type=int, metavar="N",
                   help="the bench's node id 0..15 (default 0)")
    p.add_argument("--counter", type=int, metavar="C",
                   help="the 4-bit rolling counter 0..15 (default: the next after the last "
                        "call's, from the counter file above); a repeat is ignored")
    return p


def parse(argv=None):
    """The checked arguments (argparse.Namespace); argparse's exit 2 on bad ones."""
    p = parser()
    a = p.parse_args(argv)
    if sum([a.clear, a.delta is not None, a.loss is not None]) != 1:
        p.error("give one of DELTA, --loss SHARE, --clear")
    if a.delta is not None and not (0 < a.delta <= 1):
        p.error("DELTA must be in (0, 1]")
    if a.loss is not None and not (0 <= a.loss <= 1):
        p.error("--loss SHARE must be in [0, 1]")
    if (a.node is not None and not 0 <= a.node <= 15) or \
            (a.counter is not None and not 0 <= a.counter <= 15):
        p.error("--node and --counter are 0..15")
    try:
        build(a.delta, 0, 0, loss=a.loss)
    except ValueError as e:
        p.error(str(e))
    return a


def main(argv=None):
    a = parse(argv)
    try:
        counter = take_counter(a.counter)
    except OSError as e:
        parser().error(f"the counter file {counter_file()}: {e.strerror} (give --counter C)")
    print(build(a.delta, a.node or 0, counter, loss=a.loss))
    return 0
