"""fault-frame: build a FaultInject frame for cansend (live loss of effectiveness).

    tools/fault-frame DELTA [--node N] [--counter C]     set Δ = DELTA in (0, 1]
    tools/fault-frame --loss SHARE [--node N] [--counter C]
                                                         drop State and Command frames at
                                                         random at SHARE in [0, 1] (seeded
                                                         as [fault.bus]; 0 = no loss)
    tools/fault-frame --clear [--node N] [--counter C]   back to the scenario (Δ schedule,
                                                         [fault.bus] loss share)

Prints the cansend argument, e.g.  cansend vcan0 $(tools/fault-frame 0.5)
The frame is built by hilbench.codec as the C++ encoder builds it (Δ rounded to
the 1e-4 LSB; --clear sends mode 0 with Δ 1.0 and loss 0, as FaultInjectMsg does), with the
E2E CRC-8 over the implicit data id and a 4-bit rolling counter: the plant ignores
a frame whose counter repeats the previous one, so give successive frames
successive counters. (The code of tools/fault-frame.)
"""
import argparse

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


def main(argv=None):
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
    p.add_argument("--node", type=int, default=0, metavar="N",
                   help="the bench's node id 0..15 (default 0)")
    p.add_argument("--counter", type=int, default=0, metavar="C",
                   help="the 4-bit rolling counter 0..15 (default 0); successive frames need "
                        "successive counters, a repeat is ignored")
    a = p.parse_args(argv)
    if sum([a.clear, a.delta is not None, a.loss is not None]) != 1:
        p.error("give one of DELTA, --loss SHARE, --clear")
    if a.delta is not None and not (0 < a.delta <= 1):
        p.error("DELTA must be in (0, 1]")
    if a.loss is not None and not (0 <= a.loss <= 1):
        p.error("--loss SHARE must be in [0, 1]")
    if not 0 <= a.node <= 15 or not 0 <= a.counter <= 15:
        p.error("--node and --counter are 0..15")
    try:
        print(build(a.delta, a.node, a.counter, loss=a.loss))
    except ValueError as e:
        p.error(str(e))
    return 0
