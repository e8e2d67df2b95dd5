"""fault-hook: live FaultInject frames sent on a run's bus from inside its boot.

tools/run-hil's --fault-at T:ARGS and --fault-inbox PATH run this next to the plant, in
the same kernel (User-Mode Linux or the host's), so the frames reach the run's vcan0:

    fault-hook check [--duration S | --scenario FILE] [--at T:ARGS]... [--inbox PATH]
        checks the requests before a run: T a number of seconds in [0, S) (S: --duration,
        else the scenario's [run] duration_s), ARGS the arguments of tools/fault-frame
        (0.5, --clear, --loss 0.2, --node N); exit 0 all good, 2 the first bad one named
    fault-hook run --iface NAME --report FILE [--ready FILE] [--at T:ARGS]... [--inbox PATH]
        listens to the run's RunControl start (node id, period), PlantStatus heartbeats
        (step, every 100 periods) and FaultInject frames; sends each --at request at the
        first heartbeat whose run time step × period is >= T, and each line appended to
        the inbox as it appears (fault-frame ARGS, or a FaultInject frame ID#DATA as
        tools/fault-frame prints it); ends at the plant's stop or on SIGTERM and writes
        FILE (JSON: what was sent, at which plant step; what was not, and why)
    fault-hook summary DIR
        the lines run-hil prints from DIR/fault_hook.json, DIR/metrics.json and
        DIR/log.csv: each frame sent, where Δ changed in log.csv, the plant's count of
        applied FaultInject frames; exit 1 when a request was not sent, an inbox line was
        refused, or the plant applied fewer frames than were sent

Run time is the plant's clock (its step × period, as log.csv's t_s), in lockstep and in
real time alike; a frame goes out at the heartbeat, so it lands a few periods after T
(how many depends on how fast the run goes: log.csv says where). Counters come from
tools/fault-frame's counter file and never repeat the last FaultInject counter on the
bus, so each frame is new to the plant. (The code of tools/internal/fault-hook.)
"""
import argparse
import contextlib
import io
import json
import math
import os
import shlex
import signal
import socket
import struct
import sys

from . import codec, fault_frame

ID_FAULT_INJECT, ID_RUN_CONTROL, ID_PLANT_STATUS = 0x030, 0x040, 0x100
RUN_START_LOCKSTEP, RUN_START_REALTIME, RUN_STOP = 1, 2, 3
PLANT_MODE_STOPPED = 3
CAN_FRAME = struct.Struct("=IB3x8s")


class RequestError(ValueError):
    pass


def fault_args(text, where):
    """The checked tools/fault-frame arguments of `text` (argparse.Namespace)."""
    try:
        argv = shlex.split(text)
    except ValueError as e:
        raise RequestError(f"{where}: {e}") from None
    if not argv:
        raise RequestError(f"{where}: no fault-frame arguments (e.g. 0.5, --clear)")
    said = io.StringIO()
    try:
        with contextlib.redirect_stderr(said), contextlib.redirect_stdout(said):
            return fault_frame.parse(argv)
    except SystemExit as e:  # argparse's usage and reason: the reason is its last line
        why = (said.getvalue().strip().splitlines() or [""])[-1].split("error: ", 1)[-1]
        if e.code == 0:
            why = "asks for the help text, not a frame"
        raise RequestError(f"{where}: tools/fault-frame {text}: {why}") from None


def parse_at(text, duration_s=None):
    """(t_s, fault-frame argument text) of a T:ARGS request."""
    t_text, sep, args = text.partition(":")
    where = f"--fault-at '{text}'"
    if not sep:
        raise RequestError(f"{where}: give T:ARGS, e.g. 3:0.5 or 6:--clear")
    try:
        t_s = float(t_text)
    except ValueError:
        raise RequestError(f"{where}: the time '{t_text}' is not a number of seconds") from None
    if not math.isfinite(t_s) or t_s < 0:
        raise RequestError(f"{where}: the time must be a finite number of seconds >= 0")
    if duration_s is not None and t_s >= duration_s:
        raise RequestError(f"{where}: the run ends at {duration_s:g} s, before {t_s:g} s")
    fault_args(args, where)
    return t_s, args.strip()


def scenario_duration_s(path):
    """The scenario's [run] duration_s, or None when it cannot be read (hil-plant, which
    validates the file, then says why)."""
    import tomllib
    try:
        with open(path, "rb") as f:
            value = tomllib.load(f).get("run", {}).get("duration_s")
    except (OSError, ValueError):
        return None
    return float(value) if isinstance(value, (int, float)) else None


def cmd_check(a):
    duration_s = a.duration
    if duration_s is None and a.scenario:
        duration_s = scenario_duration_s(a.scenario)
    try:
        for text in a.at:
            parse_at(text, duration_s)
        if a.inbox is not None and os.path.exists(a.inbox) and not os.path.isfile(a.inbox):
            raise RequestError(f"--fault-inbox {a.inbox}: exists and is not a regular file")
    except RequestError as e:
        print(f"run-hil: {e}", file=sys.stderr)
        return 2
    return 0


class Hook:
    """The listening socket, the run's node, period and step, and what was sent."""

    def __init__(self, iface, requests, inbox):
        self.sock = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
        # Only the few frames the hook needs (about 10 per second), whatever the node.
        filters = b"".join(struct.pack("=II", i, 0x7F0)
                           for i in (ID_FAULT_INJECT, ID_RUN_CONTROL, ID_PLANT_STATUS))
        self.sock.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_FILTER, filters)
        self.sock.bind((iface,))
        self.sock.settimeout(0.05)
        self.dbc = codec.Dbc()
        self.iface = iface
        self.pending = sorted(requests)  # [(t_s, args text)]
        self.inbox, self.inbox_offset = inbox, 0
        self.node = self.period_s = None
        self.step = 0
        self.stopped = False
        self.last_counter = {}  # node -> counter of the last FaultInject seen or sent
        self.sent, self.refused = [], []

    def receive(self):
        try:
            raw = self.sock.recv(16)
        except socket.timeout:
            return
        can_id, dlc, data = CAN_FRAME.unpack(raw)
        name, status, values = codec.decode(self.dbc, can_id, data[:dlc])
        if status != "ok":
            return
        node = can_id & codec.NODE_MASK
        if name == "FaultInject":
            self.last_counter[node] = int(values["Counter"])
        elif name == "RunControl":
            command = int(values["RunCommand"])
            if command in (RUN_START_LOCKSTEP, RUN_START_REALTIME) and self.node in (None, node):
                self.node, self.period_s = node, values["PeriodNs"] * 1e-9
            elif command == RUN_STOP and node == self.node:
                self.stopped = True
        elif name == "PlantStatus" and node == self.node:
            self.step = max(self.step, int(values["Step"]))
            self.stopped = self.stopped or int(values["Mode"]) == PLANT_MODE_STOPPED

    def send(self, source, request, args):
        """Sends the frame of fault-frame `args` (a Namespace) or of a ID#DATA text. A text
        frame whose counter repeats the last FaultInject on the bus (one printed by another
        user's counter file: root's inside User-Mode Linux) is sent with a fresh counter."""
        if isinstance(args, str):
            can_id, data = codec.parse_cansend_text(args)
            if data[1] & 0x0F == self.last_counter.get(can_id & codec.NODE_MASK):
                args = self.request_of(can_id, data)
        if not isinstance(args, str):
            node = self.node if args.node is None else args.node
            counter = fault_frame.take_counter(args.counter)
            if args.counter is None and counter == self.last_counter.get(node):
                counter = fault_frame.take_counter()
            text = fault_frame.build(args.delta, node, counter, dbc=self.dbc, loss=args.loss)
            can_id, data = codec.parse_cansend_text(text)
        self.sock.send(CAN_FRAME.pack(can_id, len(data), data.ljust(8, b"\0")))
        self.last_counter[can_id & codec.NODE_MASK] = data[1] & 0x0F
        self.sent.append({"source": source, "request": request,
                          "frame": codec.cansend_text(can_id, data), "plant_step": self.step,
                          "t_s": round(self.step * self.period_s, 9)})

    def request_of(self, can_id, data):
        """The fault-frame arguments (a Namespace, no counter) of a valid FaultInject frame;
        the frame text itself when it does not decode (the plant then counts it)."""
        name, status, v = codec.decode(self.dbc, can_id, data)
        if name != "FaultInject" or status != "ok":
            return codec.cansend_text(can_id, data)
        mode = int(v["Mode"])
        return argparse.Namespace(
            delta=v["Delta"] if mode == fault_frame.MODE_OVERRIDE_DELTA else None,
            loss=v["LossShare"] if mode == fault_frame.MODE_OVERRIDE_LINK_LOSS else None,
            clear=mode == fault_frame.MODE_FOLLOW_SCHEDULE, node=can_id & codec.NODE_MASK,
            counter=None)

    def fire_due(self):
        while self.pending and self.step * self.period_s >= self.pending[0][0]:
            t_s, args = self.pending.pop(0)
            self.send("fault-at", f"{t_s:g}:{args}", fault_frame.parse(shlex.split(args)))

    def inbox_lines(self):
        """The complete lines appended to the inbox since the last call."""
        try:
            size = os.path.getsize(self.inbox)
        except OSError:
            return []
        if size < self.inbox_offset:  # truncated: read it again from the start
            self.inbox_offset = 0
        if size == self.inbox_offset:
            return []
        with open(self.inbox, "rb") as f:
            f.seek(self.inbox_offset)
            chunk = f.read(size - self.inbox_offset)
        complete = chunk[:chunk.rfind(b"\n") + 1]
        self.inbox_offset += len(complete)
        return [ln.strip() for ln in complete.decode("utf-8", "replace").splitlines()
                if ln.strip()]

    def read_inbox(self):
        for line in self.inbox_lines():
            why = self.inbox_refusal(line)
            if why:
                self.refused.append({"line": line, "why": why})
                print(f"fault-hook: inbox line '{line}' refused: {why}", file=sys.stderr)
                continue
            args = line if "#" in line else fault_frame.parse(shlex.split(line))
            self.send("inbox", line, args)
            last = self.sent[-1]
            print(f"fault-hook: inbox '{line}' sent as {last['frame']} at the heartbeat of "
                  f"plant step {last['plant_step']} (t = {last['t_s']:.3f} s)", file=sys.stderr,
                  flush=True)

    @staticmethod
    def inbox_refusal(line):
        """Why an inbox line cannot be sent, or ""."""
        if "#" in line:
            try:
                can_id, data = codec.parse_cansend_text(line)
            except ValueError:
                return "not a frame ID#DATA"
            if can_id & ~codec.NODE_MASK != ID_FAULT_INJECT or len(data) != 6:
                return "not a FaultInject frame (ids 030..03F, 6 bytes)"
            return ""
        try:
            fault_args(line, "inbox")
        except RequestError as e:
            return str(e)
        return ""

    def report(self):
        why = "the run ended first" if self.period_s else "the run's start was never seen"
        return {"iface": self.iface, "node": self.node, "period_s": self.period_s,
                "sent": self.sent, "refused": self.refused,
                "not_sent": [{"request": f"{t:g}:{args}", "why": why}
                             for t, args in self.pending]}


def cmd_run(a):
    requests = [parse_at(text) for text in a.at]
    hook = Hook(a.iface, requests, a.inbox)
    ended = []
    signal.signal(signal.SIGTERM, lambda *_: ended.append(True))
    if a.ready:
        with open(a.ready, "w"):
            pass
    while not ended and not hook.stopped:
        hook.receive()
        if hook.period_s is None:
            continue
        hook.fire_due()
        if hook.inbox:
            hook.read_inbox()
    tmp = a.report + ".tmp"
    with open(tmp, "w") as f:
        json.dump(hook.report(), f, indent=1)
    os.replace(tmp, a.report)
    return 0


def delta_changes(log_csv, limit=12):
    """[(t_s, from, to)] where log.csv's delta column changes."""
    import csv
    changes, last = [], None
    with open(log_csv) as f:
        for row in csv.DictReader(f):
            d = float(row["delta"])
            if last is not None and d != last:
                changes.append((float(row["t_s"]), last, d))
            last = d
    return changes[:limit]


def cmd_summary(a):
    with open(os.path.join(a.dir, "fault_hook.json")) as f:
        rep = json.load(f)
    failed = False
    for s in rep["sent"]:
        print(f"  fault {s['source']} {s['request']}: {s['frame']} sent at the heartbeat of "
              f"plant step {s['plant_step']} (t = {s['t_s']:.3f} s)")
    for s in rep["not_sent"]:
        print(f"  fault --fault-at {s['request']}: NOT sent: {s['why']}")
        failed = True
    for s in rep["refused"]:
        print(f"  fault inbox '{s['line']}': refused: {s['why']}")
        failed = True
    try:
        with open(os.path.join(a.dir, "metrics.json")) as f:
            applied = json.load(f)["timing"]["bus"]["fault_frames_applied"]
    except (OSError, KeyError, ValueError):
        applied = None
    if applied is not None:
        print(f"  faults: the plant applied {applied} FaultInject frame(s) of "
              f"{len(rep['sent'])} sent (metrics.json timing.bus.fault_frames_applied)")
        failed = failed or applied < len(rep["sent"])
    log_csv = os.path.join(a.dir, "log.csv")
    if os.path.exists(log_csv):
        changes = delta_changes(log_csv)
        text = ", ".join(f"{f:g} -> {t:g} at t = {s:.3f} s" for s, f, t in changes)
        print(f"  faults: delta in log.csv: {text or 'unchanged'}")
    return 1 if failed else 0


def main(argv=None):
    p = argparse.ArgumentParser(
        prog="tools/internal/fault-hook", formatter_class=argparse.RawDescriptionHelpFormatter,
        description=__doc__.split("\n", 1)[1].rsplit("(The code of", 1)[0],
        epilog="exit codes: 0 done, 1 (summary) a fault not sent or not applied, "
               "2 bad arguments")
    sub = p.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("check", help="check the requests before a run")
    c.add_argument("--duration", type=float, help="the run's length [s]")
    c.add_argument("--scenario", help="the scenario file (its duration_s without --duration)")
    r = sub.add_parser("run", help="inside the run's boot: listen and send")
    r.add_argument("--iface", required=True)
    r.add_argument("--report", required=True, help="the JSON written at the end")
    r.add_argument("--ready", help="a file created once the hook listens")
    for q in (c, r):
        q.add_argument("--at", action="append", default=[], metavar="T:ARGS")
        q.add_argument("--inbox", metavar="PATH")
    s = sub.add_parser("summary", help="the lines run-hil prints after the run")
    s.add_argument("dir")
    a = p.parse_args(argv)
    return {"check": cmd_check, "run": cmd_run, "summary": cmd_summary}[a.cmd](a)
