"""tools/realtime-report DIR [--lockstep SIM_DIR] [--pingpong JSON] [--png FILE] [gates]

The end-of-run table of a real-time run (hil-plant + hil-firmware --realtime, any trigger):
State -> Command latency p50/p99/p99.9/max (the plant's: clock read before the State is sent
-> kernel receive stamp of its Command), the firmware's overruns and safe-state entries, RMS
x_err after 5 s against the lockstep figure of the same scenario and rate (SIM_DIR: a hil-sim
or lockstep run directory), the saturated share; with --pingpong, the latency against a
minimal 1 kHz-paced vcan round trip of the same boot (vcan-pingpong --json). --png writes
the timing figure: latency histogram, and x_err over time with the safe-state periods shaded.

Gates (exit 1 when one fails, each printed): --max-saturated SHARE, --max-rms-ratio R (vs
--lockstep), --max-overrun SHARE, --max-latency-ratio R (p50 and p99 vs --pingpong;
--max-latency-p99-ratio R2 sets p99's own bound),
--rms-below DIR:FACTOR (this run's RMS after 5 s <= FACTOR x that run's, e.g. Z00's).
Exit: 0 ok, 1 a gate failed, 2 missing/bad input.
"""
import argparse
import csv
import json
import math
import os
import sys

from .timing_check import load_json


def fail_input(msg):
    print(f"realtime-report: {msg}", file=sys.stderr)
    sys.exit(2)


def rms_after_5s(run_dir):
    value = load_json(os.path.join(run_dir, "metrics.json")).get("rms_error_after_5s_rad")
    if value is None:
        fail_input(f"{run_dir}/metrics.json: no rms_error_after_5s_rad (run shorter than 5 s?)")
    return float(value)


def read_csv(path):
    if not os.path.isfile(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def figures(run_dir):
    """Everything the table shows, from one run directory."""
    m = load_json(os.path.join(run_dir, "metrics.json"))
    fw = load_json(os.path.join(run_dir, "firmware.json"))
    t, ft = m.get("timing", {}), fw.get("timing", {})
    periods = ft.get("periods", 0)
    # Overruns: the plant's count when it has one (each State it published not answered
    # before the next was due, timed from kernel stamps); older runs: the firmware's.
    if "states_in_period" in t:
        overruns, overrun_base, overrun_by = (t["states_unanswered_in_period"],
                                              t["states_in_period"], "plant")
    else:
        overruns, overrun_base, overrun_by = ft.get("overrun_periods", 0), periods, "firmware"
    return {
        "trigger": fw.get("trigger", "timer"),
        "compensation": fw.get("latency_compensation", "off"),
        "latency_p50_us": t.get("command_latency_p50_us"),
        "latency_p99_us": t.get("command_latency_p99_us"),
        "latency_p999_us": t.get("command_latency_p999_us"),
        "latency_max_us": t.get("command_latency_max_us"),
        "latency_samples": t.get("command_latency_samples"),
        "periods": periods,
        "overrun_periods": overruns,
        "overrun_share": overruns / max(overrun_base, 1),
        "overrun_base": overrun_base,
        "overrun_counted_by": overrun_by,
        "fw_skipped_states": ft.get("skipped_states"),
        "safe_state_entries": fw.get("safe_entries", 0),
        "safe_periods": fw.get("safe_periods", 0),
        "rms_after_5s_rad": m.get("rms_error_after_5s_rad"),
        "saturated_fraction": m.get("saturated_fraction"),
        "plant_periods": m.get("periods"),
        "plant_wake": t.get("plant_wake_latency", {}),
        "fw_system_calls_per_period": ft.get("system_calls_per_period"),
    }


def table(f, lockstep_rms, pingpong):
    def us(v):
        return "n/a" if v is None else f"{v:.0f}"
    rows = [("trigger / compensation", f"{f['trigger']} / {f['compensation']}")]
    lat = (f"p50 {us(f['latency_p50_us'])}  p99 {us(f['latency_p99_us'])}  "
           f"p99.9 {us(f['latency_p999_us'])}  max {us(f['latency_max_us'])} us")
    rows.append(("State -> Command latency", lat))
    if pingpong:
        pp = pingpong.get("rtt", pingpong.get("rtt_user"))
        rows.append(("minimal paced round trip", f"p50 {pp['p50_us']:.0f}  p99 {pp['p99_us']:.0f} "
                     f"us  (latency ratio p50 {f['latency_p50_us'] / pp['p50_us']:.2f}, p99 "
                     f"{f['latency_p99_us'] / pp['p99_us']:.2f})"))
    skipped = "" if f["fw_skipped_states"] is None else \
        f"; firmware skipped {f['fw_skipped_states']} States in backlogs"
    rows.append(("overruns", f"{f['overrun_periods']} of {f['overrun_base']} periods "
                 f"({100 * f['overrun_share']:.2f} %, {f['overrun_counted_by']}'s count: State "
                 f"not answered before the next was due{skipped})"))
    rows.append(("safe-state entries", f"{f['safe_state_entries']} ({f['safe_periods']} periods)"))
    rms = f["rms_after_5s_rad"]
    text = "n/a" if rms is None else f"{rms:.3e} rad"
    if lockstep_rms is not None and rms is not None:
        text += f"  (lockstep {lockstep_rms:.3e}: {rms / lockstep_rms:.2f}x)"
    rows.append(("RMS x_err after 5 s", text))
    sat = f["saturated_fraction"]
    rows.append(("saturated", "n/a" if sat is None else f"{100 * sat:.3f} % of "
                 f"{f['plant_periods']} periods"))
    w = f["plant_wake"]
    if w:
        rows.append(("plant wake latency", f"p50 {w['p50_us']:.0f}  p99 {w['p99_us']:.0f}  max "
                     f"{w['max_us']:.0f} us; {w['overruns']} overruns, "
                     f"{w['late_ticks_integrated']} late ticks integrated"))
    width = max(len(r[0]) for r in rows)
    return "\n".join(f"  {name:<{width}}  {value}" for name, value in rows)


def plot(run_dir, png):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    log = read_csv(os.path.join(run_dir, "log.csv"))
    trace = read_csv(os.path.join(run_dir, "timing.csv"))
    lat = [1e6 * float(r["latency_s"]) for r in log if r.get("latency_s") not in (None, "", "nan")]
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 7))
    if lat:
        top = sorted(lat)[int(0.999 * (len(lat) - 1))]
        a.hist([min(v, top) for v in lat], bins=100, color="tab:blue")
        a.set_yscale("log")
    a.set_xlabel("State -> Command latency [us] (p99.9 and above in the last bin)")
    a.set_ylabel("commands")
    t = [float(r["t_s"]) for r in log]
    e = [float(r["x_err_rad"]) for r in log]
    b.plot(t, e, lw=0.6, color="tab:red", label="x_err")
    # Safe-state periods (timing.csv `safe` column, event-triggered runs), shaded.
    period_s = 1e-9 * load_json(os.path.join(run_dir, "firmware.json"))["timing"].get(
        "period_target_ns", 1e6)
    start = None
    for r in trace + [{"period": "0", "safe": "0"}]:
        safe = r.get("safe", "0") == "1"
        k = int(r["period"])
        if safe and start is None:
            start = k
        elif not safe and start is not None:
            b.axvspan(start * period_s, max(k, start + 1) * period_s, color="0.8", lw=0)
            start = None
    b.set_xlabel("t [s]  (grey: firmware in its safe state)")
    b.set_ylabel("x_err [rad]")
    b.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="tools/realtime-report", formatter_class=argparse.RawDescriptionHelpFormatter,
        description=__doc__.split("\n", 2)[2].split("\nGates")[0],
        epilog="exit codes: 0 ok (every gate given held), 1 a gate failed, 2 missing/bad input")
    ap.add_argument("dir", metavar="DIR", help="the real-time run directory (tools/run-hil --realtime)")
    ap.add_argument("--lockstep", metavar="SIM_DIR",
                    help="a hil-sim or lockstep run of the same scenario and rate: RMS reference")
    ap.add_argument("--pingpong", metavar="JSON",
                    help="vcan-pingpong --json of the same boot: the minimal round trip")
    ap.add_argument("--png", metavar="FILE", help="write the timing figure here")
    ap.add_argument("--json", metavar="FILE", help="write the figures and failed gates here")
    ap.add_argument("--max-saturated", type=float, metavar="SHARE",
                    help="gate: saturated share of periods <= SHARE")
    ap.add_argument("--max-rms-ratio", type=float, metavar="R",
                    help="gate: RMS x_err after 5 s <= R x --lockstep's")
    ap.add_argument("--max-overrun", type=float, metavar="SHARE",
                    help="gate: overrun share of periods <= SHARE")
    ap.add_argument("--max-latency-ratio", type=float, metavar="R",
                    help="gate: latency p50 and p99 <= R x --pingpong's (needs --pingpong)")
    ap.add_argument("--max-latency-p99-ratio", type=float, metavar="R2",
                    help="with --max-latency-ratio: p99's own bound")
    ap.add_argument("--rms-below", action="append", default=[], metavar="DIR:FACTOR",
                    help="gate: RMS after 5 s <= FACTOR x DIR's (repeatable)")
    a = ap.parse_args(argv)
    f = figures(a.dir)
    lockstep_rms = rms_after_5s(a.lockstep) if a.lockstep else None
    pingpong = load_json(a.pingpong) if a.pingpong else None
    print(f"real-time run {a.dir}:")
    print(table(f, lockstep_rms, pingpong))
    if a.png:
        plot(a.dir, a.png)
        print(f"  timing figure: {a.png}")
    failed = []

    def gate(name, ok):
        print(f"  gate {'ok  ' if ok else 'FAIL'} {name}")
        if not ok:
            failed.append(name)

    rms, sat = f["rms_after_5s_rad"], f["saturated_fraction"]
    if a.max_saturated is not None:
        gate(f"saturated {100 * (sat or 0):.3f} % <= {100 * a.max_saturated:g} %",
             sat is not None and sat <= a.max_saturated)
    if a.max_rms_ratio is not None:
        ok = rms is not None and lockstep_rms is not None and rms <= a.max_rms_ratio * lockstep_rms
        gate(f"RMS after 5 s {rms} <= {a.max_rms_ratio:g} x lockstep {lockstep_rms}", ok)
    if a.max_overrun is not None:
        gate(f"overruns {100 * f['overrun_share']:.2f} % <= {100 * a.max_overrun:g} % of "
             f"{f['overrun_base']} periods",
             f["overrun_base"] > 0 and f["overrun_share"] <= a.max_overrun)
    if a.max_latency_ratio is not None:
        if not pingpong:
            fail_input("--max-latency-ratio needs --pingpong")
        pp = pingpong.get("rtt", pingpong.get("rtt_user"))
        for q in ("p50", "p99"):
            v, ref = f[f"latency_{q}_us"], pp[f"{q}_us"]
            bound = a.max_latency_ratio
            if q == "p99" and a.max_latency_p99_ratio is not None:
                bound = a.max_latency_p99_ratio
            gate(f"latency {q} {v:.0f} us <= {bound:g} x minimal round trip "
                 f"{ref:.0f} us", v is not None and v <= bound * ref)
    for spec in a.rms_below:
        other, _, factor = spec.rpartition(":")
        ref = rms_after_5s(other)
        gate(f"RMS after 5 s {rms} <= {factor} x {ref} ({other})",
             rms is not None and rms <= float(factor) * ref)
    if a.json:
        out = dict(f, lockstep_rms_after_5s_rad=lockstep_rms, gates_failed=failed)
        with open(a.json, "w") as fh:
            json.dump(out, fh, indent=1)
    return 1 if failed else 0
