"""tools/realtime-report DIR [--lockstep SIM_DIR] [--pingpong JSON] [--design JSON] [--png FILE]
                      [--expect CLAIM ...] [gates]
       tools/realtime-report --before --design JSON --pingpong JSON [--scenario TOML]
                      [--latency S]

The end-of-run table of a real-time run (hil-plant + hil-firmware --realtime, any trigger):
State -> Command latency p50/p99/p99.9/max (the plant's: clock read before the State is sent
-> kernel receive stamp of its Command) and any injected hold (hil-plant --latency), how the
firmware's steps account for the plant's periods, overruns, the safe states of both ends, RMS
x_err after 5 s against the lockstep figure of the same scenario and rate (SIM_DIR: a hil-sim
or lockstep run directory), the saturated share; with --pingpong, the latency against a
minimal paced vcan round trip of the same boot (vcan-pingpong --json). --png writes the
timing figure: latency histogram, and x_err over time with the safe-state periods shaded.

The margin (with --design: hil-sim SCENARIO --check --json [--rate HZ], its max_latency_s is
the edge, the largest latency with which the law keeps its sampling margin at this rate):
the run's latency p50/p99 plus the hold (with latency compensation: the residual |L - L_c|)
against the edge: inside, tail outside (p99 past it) or outside; for a law without
compensation that is not inside, the compensated alternative is named. --before states the
same from the minimal round trip plus the hold that will be injected, before a run.

Claims, with --design (exit 6 when one fails, each printed): within its latency margin (not
outside at p50; a run past the edge is one the design check does not cover, whatever its
outcome); never saturates, whenever the design check's input bound is below T or the ideal
run (--lockstep SIM_DIR) saturates in no period: a saturated period in real time fails it;
--expect inside-margin (p99 within too) | outside-margin (instead of the first) |
never-saturates, repeatable.

Gates (exit 1 when one fails, each printed): --max-saturated SHARE, --max-rms-ratio R (vs
--lockstep), --max-overrun SHARE, --max-latency-ratio R (p50 and p99 vs --pingpong;
--max-latency-p99-ratio R2 sets p99's own bound),
--rms-below DIR:FACTOR (this run's RMS after 5 s <= FACTOR x that run's, e.g. Z00's).
Exit: 0 ok, 1 a gate failed, 2 missing/bad input, 6 a claim failed (before 1).
"""
import argparse
import csv
import json
import math
import os
import sys

from . import realtime_margin as rm
from .timing_check import load_json

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))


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
        "injected_latency_s": t.get("injected_latency_s", 0.0),
        "effective_p50_us": t.get("effective_latency_p50_us") if t.get(
            "effective_latency_samples") else None,
        "effective_p99_us": t.get("effective_latency_p99_us"),
        "latency_estimate_us": ft.get("latency_estimate_us"),
        "compensation_fixed_s": fw.get("latency_compensation_s", 0.0),
        "compensation_extra_s": fw.get("latency_compensation_extra_s", 0.0),
        "plant_safe_entries": t.get("supervision", {}).get("safe_entries"),
        "plant_safe_periods": t.get("supervision", {}).get("safe_periods"),
        "scenario": m.get("scenario"),
        "rate_hz": m.get("control_rate_hz"),
        "accounting": rm.period_accounting(m, fw),
    }


def table(f, lockstep_rms, pingpong):
    def us(v):
        return "n/a" if v is None else f"{v:.0f}"
    rows = [("trigger / compensation", f"{f['trigger']} / {f['compensation']}")]
    lat = (f"p50 {us(f['latency_p50_us'])}  p99 {us(f['latency_p99_us'])}  "
           f"p99.9 {us(f['latency_p999_us'])}  max {us(f['latency_max_us'])} us")
    if f["injected_latency_s"]:
        lat += f"  + injected hold {1e6 * f['injected_latency_s']:.0f} us (hil-plant --latency)"
    rows.append(("State -> Command latency", lat))
    if f["effective_p50_us"] is not None:
        rows.append(("the law's latency L", f"p50 {us(f['effective_p50_us'])}  p99 "
                     f"{us(f['effective_p99_us'])} us (the sample's age when its Command takes "
                     "effect: the plant's wake delay + the above + any hold)"))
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
    if f["accounting"]:
        rows.append(("periods", rm.accounting_words(f["accounting"])))
    safe = f"firmware {f['safe_state_entries']} ({f['safe_periods']} periods)"
    if f["plant_safe_entries"] is not None:
        safe += (f"; plant's drive timeout {f['plant_safe_entries']} ({f['plant_safe_periods']} "
                 "periods with the torque off)")
    rows.append(("safe-state entries", safe))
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


def parser():
    ap = argparse.ArgumentParser(
        prog="tools/realtime-report", formatter_class=argparse.RawDescriptionHelpFormatter,
        description=__doc__.split("\n", 4)[4].split("\nGates")[0],
        epilog="exit codes: 0 ok (every claim and gate held), 1 a gate failed, 2 missing/bad "
               "input, 6 a claim failed (never saturates, --expect)")
    ap.add_argument("dir", metavar="DIR", nargs="?",
                    help="the real-time run directory (tools/run-hil --realtime)")
    ap.add_argument("--before", action="store_true",
                    help="no run yet: the margin expected from --pingpong and --latency")
    ap.add_argument("--lockstep", metavar="SIM_DIR",
                    help="a hil-sim or lockstep run of the same scenario and rate: RMS "
                         "reference and the ideal run of the never-saturate claim")
    ap.add_argument("--pingpong", metavar="JSON",
                    help="vcan-pingpong --json of the same boot: the minimal round trip")
    ap.add_argument("--design", metavar="JSON",
                    help="hil-sim SCENARIO --check --json [--rate HZ]: the latency edge")
    ap.add_argument("--scenario", metavar="TOML",
                    help="with --before: the scenario (its latency compensation)")
    ap.add_argument("--latency", type=float, default=0.0, metavar="S",
                    help="with --before: the hold hil-plant will inject [s]")
    ap.add_argument("--expect", action="append", default=[], choices=rm.EXPECTATIONS,
                    help="a claim the run must hold (repeatable): exit 6 when it does not")
    ap.add_argument("--png", metavar="FILE", help="write the timing figure here")
    ap.add_argument("--json", metavar="FILE", help="write the figures, margin, claims and "
                    "failed gates here")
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
    return ap


def round_trip(pingpong):
    return pingpong.get("rtt", pingpong.get("rtt_user"))


def alternative_path(name):
    """The scenario's compensated variant under scenarios/variants, relative to the root."""
    if not name:
        return None
    rel = os.path.join("scenarios", "variants", f"{name}_compensated.toml")
    return rel if os.path.isfile(os.path.join(ROOT, rel)) else None


def scenario_compensation(path):
    """(mode, L [s]) of a scenario's [controller] latency compensation."""
    import tomllib
    try:
        with open(path, "rb") as fh:
            c = tomllib.load(fh).get("controller", {})
    except (OSError, ValueError) as e:
        fail_input(f"{path}: {e}")
    return c.get("latency_compensation", "off"), float(c.get("latency_compensation_s", 0.0))


def before(a):
    """--before: the margin expected from the minimal round trip plus the hold."""
    if not (a.design and a.pingpong):
        fail_input("--before needs --design and --pingpong")
    if not (a.latency >= 0 and math.isfinite(a.latency)):
        fail_input(f"--latency {a.latency}: not a finite latency >= 0")
    design, pp = load_json(a.design), round_trip(load_json(a.pingpong))
    mode, fixed_s = scenario_compensation(a.scenario) if a.scenario else ("off", 0.0)
    mg = rm.before_run(design, 1e-6 * pp["p50_us"], 1e-6 * pp["p99_us"], a.latency, mode,
                       fixed_s)
    rate = 1.0 / design["period_s"]
    hold = f" + injected hold {rm.us(a.latency)}" if a.latency else ""
    print(f"margin before the run ({rate:g} Hz, latency compensation {mode}): minimal paced "
          f"round trip p50 {pp['p50_us']:.0f} us, p99 {pp['p99_us']:.0f} us{hold} (the plant's "
          "wake delay comes on top, measured in the run): " + rm.margin_words(mg, "before"))
    if mg["verdict"] != rm.INSIDE and mode == "off":
        name = os.path.basename(a.scenario)[:-5] if a.scenario else None
        print("  " + rm.alternative_words(False, alternative_path(name)))
    return 0


def after_margin(f, design):
    """The run's margin (None without --design or a latency figure)."""
    if design is None or f["latency_p50_us"] is None or not f["latency_samples"]:
        return None
    hold = f["injected_latency_s"] or 0.0
    if f["effective_p50_us"] is not None:  # the plant's own figure: wake delay and hold in it
        p50, p99 = 1e-6 * f["effective_p50_us"], 1e-6 * f["effective_p99_us"]
    else:
        p50, p99 = 1e-6 * f["latency_p50_us"] + hold, 1e-6 * f["latency_p99_us"] + hold
    est = None if f["latency_estimate_us"] is None or f["compensation"] != "measured" \
        else 1e-6 * f["latency_estimate_us"]
    comp = rm.compensation_latency_s(f["compensation"], f["compensation_fixed_s"],
                                     f["compensation_extra_s"], p50, est)
    return rm.margin(p50, p99, design["max_latency_s"], comp)


def margin_and_claims(f, design, ideal, expect):
    """Prints the margin, the claims and the alternative; returns (margin, claims)."""
    mg = after_margin(f, design)
    if mg is not None:
        hold = f" (hold {rm.us(f['injected_latency_s'])} included)" if f["injected_latency_s"] \
            else ""
        if f["effective_p50_us"] is None:
            hold += " (State -> Command: the plant's wake delay not included)"
        print(f"  margin ({f['rate_hz']:g} Hz, latency compensation {f['compensation']}): "
              + rm.margin_words(mg, "after") + hold)
    elif design is None:
        print("  margin: not stated (no --design)")
    # The claims go with the design check (without --design, only those --expect names).
    basis = rm.never_saturate_basis(design, ideal) if design is not None else (False, "")
    cl = rm.claims(f["saturated_fraction"], f["plant_periods"], basis, expect, mg)
    for name, _, words in cl:
        print(f"  claim {name}: {words}")
    failed = [c for c in cl if not c[1]]
    if (failed or (mg and mg["verdict"] != rm.INSIDE)) and f["compensation"] == "off":
        print("  " + rm.alternative_words(False, alternative_path(f["scenario"])))
    return mg, cl


def gates(a, f, lockstep_rms, pingpong):
    """The gates given; returns the names of those that failed."""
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
        pp = round_trip(pingpong)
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
    return failed


def main(argv=None):
    a = parser().parse_args(argv)
    if a.before:
        return before(a)
    if not a.dir:
        fail_input("no run directory given (DIR, or --before)")
    f = figures(a.dir)
    lockstep_rms = rms_after_5s(a.lockstep) if a.lockstep else None
    ideal = load_json(os.path.join(a.lockstep, "metrics.json")) if a.lockstep else None
    pingpong = load_json(a.pingpong) if a.pingpong else None
    design = load_json(a.design) if a.design else None
    print(f"real-time run {a.dir}:")
    print(table(f, lockstep_rms, pingpong))
    if a.png:
        plot(a.dir, a.png)
        print(f"  timing figure: {a.png}")
    mg, cl = margin_and_claims(f, design, ideal, a.expect)
    failed = gates(a, f, lockstep_rms, pingpong)
    claims_failed = [name for name, held, _ in cl if not held]
    if a.json:
        out = dict(f, lockstep_rms_after_5s_rad=lockstep_rms, gates_failed=failed, margin=mg,
                   margin_words=None if mg is None else rm.margin_words(mg, "after"),
                   claims=[{"claim": n, "held": h, "words": w} for n, h, w in cl],
                   claims_failed=claims_failed)
        out["accounting"] = None if f["accounting"] is None else \
            rm.accounting_words(f["accounting"])
        with open(a.json, "w") as fh:
            json.dump(out, fh, indent=1)
    if claims_failed:
        return rm.CLAIM_FAILED_EXIT
    return 1 if failed else 0
