"""tools/internal/demo-report: the end of tools/demo (code: hilbench/demo_report.py).

  demo-report --out DIR [--lockstep NAME=HIL_DIR:SIM_DIR ...] [--realtime NAME=HIL_DIR:SIM_DIR]
              [--require-held]

For every lockstep run: its log.csv must be byte-identical to hil-sim's (SIM_DIR) and its
bus record complete (metrics.json "bus_record", written by tools/run-hil). For the real-time
run: it "held" when it never saturated and its RMS x̄ after 5 s is within 2x hil-sim's over
the same span; --require-held makes a run that did not hold a failure.
Writes the per-run figures into each run directory, DIR/demo_compare.png (the lockstep runs
overlaid) and DIR/demo_table.txt, and prints the table.

Exit codes: 0 every check passed, 1 a check failed (each named on stderr), 2 bad input.
"""
import argparse
import json
import os
import sys

HELD_RMS_FACTOR = 2.0  # real time "held": RMS after 5 s within this factor of hil-sim's


def fail(msg):
    print(f"demo-report: {msg}", file=sys.stderr)
    sys.exit(2)


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")


def parse_run(text):
    name, _, dirs = text.partition("=")
    hil, _, sim = dirs.partition(":")
    if not (name and hil and sim):
        fail(f"{text!r}: expected NAME=HIL_DIR:SIM_DIR")
    return name, hil, sim


def num(value, spec, unit=""):
    return "n/a" if value is None else f"{value:{spec}}" + (f" {unit}" if unit else "")


def identical_logs(hil, sim):
    with open(os.path.join(hil, "log.csv"), "rb") as a, open(os.path.join(sim, "log.csv"),
                                                             "rb") as b:
        return a.read() == b.read()


def record_problem(m):
    """The bus-record check's failure text (tools/run-hil writes metrics["bus_record"])."""
    rec = m.get("bus_record")
    if rec is None:
        return None
    return None if rec.get("complete") else rec.get("problem", "bus record incomplete")


def held(m, ms):
    """(held?, why) of a real-time run m against hil-sim's ms over the same span."""
    sat, rms, rms_sim = (m.get("saturated_fraction"), m.get("rms_error_after_5s_rad"),
                         ms.get("rms_error_after_5s_rad"))
    if sat is None or rms is None or rms_sim is None:
        return False, "no figure after 5 s (run shorter than 5 s)"
    if sat > 0:
        return False, f"saturated {100 * sat:.2f} % of the periods"
    if rms > HELD_RMS_FACTOR * rms_sim:
        return False, (f"RMS after 5 s {rms:.3e} rad > {HELD_RMS_FACTOR:g}x hil-sim's "
                       f"{rms_sim:.3e} rad")
    return True, f"no saturation, RMS within {HELD_RMS_FACTOR:g}x hil-sim's"


def realtime_notes(rt_dir, m):
    """The real-time run's own counts in words: how the firmware's steps account for the
    plant's periods (when it stepped fewer than 99 % of them), and the margin and claims
    tools/run-hil's realtime-report stated (realtime_report.json)."""
    from .realtime_margin import accounting_words, period_accounting
    notes = ""
    fw_path = os.path.join(rt_dir, "firmware.json")
    acc = period_accounting(m, read_json(fw_path)) if os.path.isfile(fw_path) else None
    if acc is not None and acc[0] < 0.99 * acc[1]:
        notes += "; " + accounting_words(acc)
    rr_path = os.path.join(rt_dir, "realtime_report.json")
    if os.path.isfile(rr_path):
        rr = read_json(rr_path)
        if rr.get("margin"):
            notes += f"; {rr['margin']['verdict']} its latency margin"
        if rr.get("claims_failed"):
            notes += "; claims FAILED: " + ", ".join(rr["claims_failed"])
    return notes


def table(rows):
    head = ("run", "RMS x̄ after 5 s", "peak |τ| vs T", "saturated", "latency p50 / p99",
            "check")
    lines = [head] + rows
    widths = [max(len(r[i]) for r in lines) for i in range(len(head))]
    out = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in lines]
    out.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(out)


def row(name, m, verdict):
    T = m.get("T_Nm")
    peak = m.get("peak_abs_tau_Nm")
    peak_text = num(peak, ".4g") + f" / {T:g} N·m" + (" (= T)" if peak is not None and T
                                                       and peak >= T * (1 - 1e-9) else "")
    sat = m.get("saturated_fraction")
    t = m.get("timing", {})
    lat = "—"
    if "command_latency_p50_us" in t:
        lat = f"{t['command_latency_p50_us']:.0f} / {t['command_latency_p99_us']:.0f} us"
    return (name, num(m.get("rms_error_after_5s_rad"), ".3e", "rad"), peak_text,
            num(None if sat is None else 100 * sat, ".2f", "%"), lat, verdict)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="demo-report", description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--lockstep", action="append", default=[], type=parse_run)
    ap.add_argument("--realtime", type=parse_run)
    ap.add_argument("--require-held", action="store_true")
    ap.add_argument("--no-plot", action="store_true")
    a = ap.parse_args(argv)

    failures, rows, lockstep_runs = [], [], []
    for name, hil, sim in a.lockstep:
        m = read_json(os.path.join(hil, "metrics.json"))
        checks = []
        if identical_logs(hil, sim):
            checks.append("log.csv = hil-sim's")
        else:
            failures.append(f"{name}: log.csv over vcan0 differs from hil-sim's ({sim})")
            checks.append("log.csv DIFFERS from hil-sim's")
        problem = record_problem(m)
        if problem:
            failures.append(f"{name}: {problem}")
            checks.append("bus record INCOMPLETE")
        rows.append(row(name + " (lockstep)", m, "; ".join(checks)))
        lockstep_runs.append(hil)
    rt_dir = None
    if a.realtime:
        name, rt_dir, sim = a.realtime
        m, ms = read_json(os.path.join(rt_dir, "metrics.json")), read_json(
            os.path.join(sim, "metrics.json"))
        ok, why = held(m, ms)
        why += realtime_notes(rt_dir, m)
        problem = record_problem(m)
        if problem:
            failures.append(f"{name} (real time): {problem}")
            why += "; bus record INCOMPLETE"
        if not ok and a.require_held:
            failures.append(f"{name} (real time) did not hold: {why}")
        rows.append(row(name + " (real time)", m, ("held: " if ok else "did NOT hold: ") + why))

    text = table(rows)
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "demo_table.txt"), "w") as f:
        f.write(text + "\n")
    written = []
    if not a.no_plot:
        from .plotting import data, demo, runs, timing
        loaded = [data.Run(d) for d in lockstep_runs]
        for d, run in zip(lockstep_runs, loaded):
            written += runs.run_figures(run, [], first_s=3.0)
        if rt_dir:
            written += runs.run_figures(data.Run(rt_dir), [], first_s=3.0)
            if os.path.isfile(os.path.join(rt_dir, "timing.csv")):
                with open(os.path.join(rt_dir, "timing.csv")) as fh:
                    event_triggered = "state_to_command_ns" in fh.readline()
                if event_triggered:  # latency histogram + error with safe-state shading
                    from .realtime_report import plot as realtime_plot
                    png = os.path.join(rt_dir, "timing.png")
                    realtime_plot(rt_dir, png)
                    written.append(png)
                else:
                    written += timing.timing_figures(rt_dir)
        if len(loaded) > 1:
            written.append(demo.comparison_figure(loaded, a.out))
    print(text)
    if written:
        print(f"figures: {len(written)} PNGs; comparison: "
              f"{os.path.join(a.out, 'demo_compare.png') if len(lockstep_runs) > 1 else '-'}")
    for f_ in failures:
        print(f"demo: FAILED: {f_}", file=sys.stderr)
    return 1 if failures else 0
