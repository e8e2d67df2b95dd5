#!/usr/bin/python3
"""Live faults through the user's path (CTest label `vcan`): `tools/run-hil SCENARIO
--lockstep --duration D --fault-at 3:0.5 --fault-at 6:--clear` sends two FaultInject
frames on the run's own bus, inside its boot, each with a counter of its own (no
--counter given), and log.csv shows both: Δ is the scenario's (1.0 before its first
change at 10 s) up to the first, 0.5 from there, the scenario's again after the clear.
Bad requests (a time past the run's end, a Δ out of range, no T:) exit 2 before anything runs.

  live_fault_test.py --bin BIN_DIR --root SOURCE_DIR SCENARIO DURATION_S

Exit: 0 pass, 1 fail (the message says what).
"""
import csv
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from support import check, parser  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
from hilbench.codec import parse_candump_line  # noqa: E402

INJECT_S, CLEAR_S, DELTA = 3.0, 6.0, 0.5
# The frame goes out at the first PlantStatus heartbeat (100 periods) at or past T and is
# applied when the plant reads it: a few to a few hundred periods later, however fast the
# lockstep run goes.
LANDS_WITHIN_S = 1.0
SCENARIO_DELTA = 1.0  # example2_spsd's Δ before its schedule's first change at 10 s


def run_hil(a, out, *faults, extra=()):
    cmd = [os.path.join(a.root, "tools", "run-hil"), a.scenario, "--lockstep", "--duration",
           str(a.duration), "--out", out, "--no-plot", "--quiet", *extra]
    for f in faults:
        cmd += ["--fault-at", f]
    env = dict(os.environ, HIL_BIN=a.bin,
               HIL_FAULT_COUNTER_FILE=os.path.join(os.path.dirname(out), "counter"))
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=1200)


def check_refusals(a, work):
    """Bad requests: exit 2, the reason named, no run directory written."""
    for bad, says in ((f"{a.duration + 1:g}:0.5", "the run ends at"),
                      ("3:1.5", "DELTA must be in (0, 1]"), ("0.5", "give T:ARGS"),
                      ("x:--clear", "not a number"), ("3:--loss 2", "[0, 1]")):
        out = os.path.join(work, "refused")
        r = run_hil(a, out, bad)
        check(r.returncode == 2 and says in r.stderr and not os.path.exists(out),
              f"--fault-at '{bad}' refused before the run: exit {r.returncode}, "
              f"'{says}' in the message, nothing written")


def delta_segments(log_csv):
    """[(t_first, delta)] of the runs of equal Δ in log.csv."""
    segments = []
    with open(log_csv) as f:
        for row in csv.DictReader(f):
            d = float(row["delta"])
            if not segments or segments[-1][1] != d:
                segments.append((float(row["t_s"]), d))
    return segments


def fault_frames_on_bus(candump_log):
    """The FaultInject frames (ids 0x030..0x03F) of a candump -L record, as ID#DATA."""
    frames = []
    with open(candump_log, encoding="utf-8", errors="replace") as f:
        for line in f:
            p = parse_candump_line(line)
            if p and p[4] == "data" and p[2] & 0x7F0 == 0x030:
                frames.append(f"{p[2]:03X}#{p[3].hex().upper()}")
    return frames


def main():
    p = parser(__doc__.split("\n")[0], bin_dir=True)
    p.add_argument("scenario")
    p.add_argument("duration", type=float)
    a = p.parse_args()
    with tempfile.TemporaryDirectory(prefix="live_fault_test.") as work:
        check_refusals(a, work)
        out = os.path.join(work, "hil")
        start = time.monotonic()
        r = run_hil(a, out, f"{INJECT_S:g}:{DELTA:g}", f"{CLEAR_S:g}:--clear")
        wall_s = time.monotonic() - start
        print(r.stdout + r.stderr)
        check(r.returncode == 0, f"tools/run-hil --fault-at ... exits 0 (got {r.returncode}, "
                                 f"{wall_s:.1f} s wall for {a.duration:g} s)")
        segments = delta_segments(os.path.join(out, "log.csv"))
        print(f"delta segments of log.csv [(from t_s, delta)]: {segments}")
        check(len(segments) == 3 and [d for _, d in segments] ==
              [SCENARIO_DELTA, DELTA, SCENARIO_DELTA],
              f"Δ in log.csv goes {SCENARIO_DELTA:g} -> {DELTA:g} -> {SCENARIO_DELTA:g}")
        t_in, t_out = segments[1][0], segments[2][0]
        check(INJECT_S <= t_in < INJECT_S + LANDS_WITHIN_S,
              f"Δ := {DELTA:g} lands at t = {t_in:.3f} s, within {LANDS_WITHIN_S:g} s after "
              f"--fault-at {INJECT_S:g}")
        check(CLEAR_S <= t_out < CLEAR_S + LANDS_WITHIN_S,
              f"--clear lands at t = {t_out:.3f} s, within {LANDS_WITHIN_S:g} s after "
              f"--fault-at {CLEAR_S:g}")
        with open(os.path.join(out, "fault_hook.json")) as f:
            hook = json.load(f)
        sent = [s["frame"] for s in hook["sent"]]
        counters = {int(s[7], 16) for s in sent}  # ID#DATA: the counter, low nibble of byte 1
        check(len(sent) == 2 and len(counters) == 2 and not hook["not_sent"],
              f"two frames sent, with two counters of their own: {sent}")
        with open(os.path.join(out, "metrics.json")) as f:
            applied = json.load(f)["timing"]["bus"]["fault_frames_applied"]
        check(applied == 2, f"the plant applied both (fault_frames_applied {applied})")
        on_bus = fault_frames_on_bus(os.path.join(out, "candump.log"))
        check(on_bus == sent, f"the run's bus record holds exactly those frames ({on_bus})")
        check("delta in log.csv: 1 -> 0.5 at t = " in r.stdout,
              "run-hil's summary names where Δ changed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
