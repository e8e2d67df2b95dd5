"""A real-time run's margin against the design check, and the claims it is held to.

Pure functions on parsed JSON (no files, no printing), used by tools/realtime-report and
tools/internal/demo-report, unit-tested in tests/hil/margin_report_test.py.

- The edge: the design check's largest command latency with which the law keeps its
  sampling margin at this rate (`hil-sim SCENARIO --check --json [--rate HZ]`, key
  max_latency_s: ω·(T_s + L) <= the calibrated limit; docs/design_check.md). With latency
  compensation on, what counts is the residual |L - L_c| (the error of the latency the law
  predicts over), against the same edge.
- Before a run, from the minimal paced round trip of the same boot (vcan-pingpong) plus any
  injected hold, the latency the loop is expected to have; after it, the plant's measured
  State -> Command latency plus the hold. inside: p99 within the edge; tail outside: p50
  within, p99 past it; outside: p50 past it.
- The claims a run is held to: it ran within its latency margin at p50 (not outside); and,
  when the law should never saturate, it did not: the design check's input bound is below T
  (the proof's), or its ideal run (hil-sim, the same scenario and rate, no latency)
  saturates in no period (the paper's Example 2 claim for SP-SD, reproduced). --expect adds
  inside-margin (p99 within too), outside-margin (instead of the first), never-saturates.
"""

CLAIM_FAILED_EXIT = 6  # tools/realtime-report, tools/run-hil, tools/demo: a claim failed

INSIDE, TAIL_OUTSIDE, OUTSIDE = "inside", "tail outside", "outside"
EXPECTATIONS = ("inside-margin", "outside-margin", "never-saturates")


def us(seconds):
    return f"{1e6 * seconds:.0f} us"


def verdict(residual_p50_s, residual_p99_s, edge_s):
    """inside / tail outside / outside of the residual latency quantiles against the edge."""
    if residual_p99_s <= edge_s:
        return INSIDE
    return TAIL_OUTSIDE if residual_p50_s <= edge_s else OUTSIDE


def compensation_latency_s(mode, fixed_s, extra_s, median_latency_s, estimate_s=None):
    """The L_c the law predicts over [s], or None without compensation. fixed: the
    scenario's L plus the known extra delay; measured: the firmware's estimate when the run
    gave one (it includes the extra delay), else the median latency it converges to."""
    if mode in (None, "off"):
        return None
    if mode == "fixed":
        return fixed_s + extra_s
    return estimate_s if estimate_s is not None else median_latency_s


def margin(p50_s, p99_s, edge_s, comp_s=None):
    """The margin of a loop whose latency has quantiles p50_s/p99_s [s] (hold included),
    against edge_s; comp_s: the compensation's L_c (None: off)."""
    if comp_s is None:
        r50, r99 = p50_s, p99_s
    else:
        r50 = abs(p50_s - comp_s)
        r99 = max(r50, abs(p99_s - comp_s))
    return {"latency_p50_s": p50_s, "latency_p99_s": p99_s, "edge_s": edge_s,
            "compensation_latency_s": comp_s, "residual_p50_s": r50, "residual_p99_s": r99,
            "verdict": verdict(r50, r99, edge_s)}


def margin_words(mg, when):
    """One sentence: the latency (or residual) against the edge and the verdict."""
    if mg["compensation_latency_s"] is None:
        what = (f"latency p50 {us(mg['latency_p50_s'])}, p99 {us(mg['latency_p99_s'])} "
                f"against the design check's edge {us(mg['edge_s'])}")
    else:
        what = (f"latency p50 {us(mg['latency_p50_s'])}, p99 {us(mg['latency_p99_s'])}, "
                f"compensated over L_c {us(mg['compensation_latency_s'])}: residual "
                f"|L - L_c| p50 {us(mg['residual_p50_s'])}, p99 {us(mg['residual_p99_s'])} "
                f"against the design check's edge {us(mg['edge_s'])}")
    if mg["edge_s"] <= 0:
        what += " (the period alone is past the sampling limit: no latency margin at this rate)"
    v = mg["verdict"]
    if when == "before":
        head = {INSIDE: "expected inside its margin",
                TAIL_OUTSIDE: "expected inside at p50 but its tail (p99) OUTSIDE its margin",
                OUTSIDE: "expected OUTSIDE its margin"}[v]
    else:
        head = {INSIDE: "inside its margin",
                TAIL_OUTSIDE: "inside at p50, its tail (p99) OUTSIDE its margin",
                OUTSIDE: "OUTSIDE its margin (p50 past the edge)"}[v]
    return f"{head}: {what}"


def never_saturate_basis(design, ideal_metrics):
    """(claimed, why): whether the law should never saturate in this scenario and rate."""
    T = (design or {}).get("T_Nm")
    bound = (design or {}).get("input_bound_Nm")
    if design and (design.get("input_bound_within_T") or design.get("input_bound_tight_within_T")):
        return True, f"the design check's input bound {bound:.3g} N·m is below T = {T:g} N·m"
    proof = "" if bound is None or T is None else \
        f"; the design check's input bound {bound:.3g} N·m does not prove it below T = {T:g} N·m"
    if ideal_metrics is not None and ideal_metrics.get("saturated_fraction") is not None:
        if ideal_metrics["saturated_fraction"] == 0:
            return True, ("its ideal run (hil-sim, the same scenario and rate) saturates in no "
                          "period" + proof)
        return False, (f"its ideal run saturates {100 * ideal_metrics['saturated_fraction']:.2f} "
                       "% of the periods: no never-saturate claim" + proof)
    return False, "no basis for a never-saturate claim (no design input bound below T, no ideal run)"


def claims(saturated_fraction, periods, basis, expect, mg):
    """The claims checked on a run: [(name, held, words)]. basis: never_saturate_basis's;
    expect: --expect names; mg: the after-run margin (None: not known). Always, when the
    margin is known (and outside-margin is not expected): the law ran within its latency
    margin at p50 (a run past it is one the design check does not cover, whatever its
    outcome)."""
    out = []
    if mg is not None and "outside-margin" not in expect:
        held = mg["verdict"] != OUTSIDE
        out.append(("within its latency margin", held,
                    f"{'held' if held else 'FAILED'}: residual latency p50 "
                    f"{us(mg['residual_p50_s'])} against the edge {us(mg['edge_s'])} (the run "
                    f"was {mg['verdict']} its margin)"))
    sat = saturated_fraction
    sat_words = "n/a" if sat is None else f"saturated {100 * sat:.3f} % of {periods} periods"
    if basis[0] or "never-saturates" in expect:
        why = basis[1] if basis[0] else "--expect never-saturates"
        held = sat is not None and sat == 0
        out.append(("never saturates", held, f"{'held' if held else 'FAILED'}: {sat_words} "
                    f"(claimed because {why})"))
    for e in expect:
        if e in ("inside-margin", "outside-margin"):
            if mg is None:
                out.append((e, False, "FAILED: no margin known (no design check or latency)"))
                continue
            inside = mg["verdict"] == INSIDE
            held = inside if e == "inside-margin" else not inside
            out.append((e, held, f"{'held' if held else 'FAILED'}: the run was {mg['verdict']} "
                        "its margin"))
    return out


def alternative_words(compensated, alternative_path):
    """The compensated alternative, for a law without compensation outside its margin."""
    if compensated:
        return None
    where = f" {alternative_path}" if alternative_path else ""
    return ("the latency-compensated law is the alternative:" + where +
            " ([controller] latency_compensation = \"measured\": the firmware predicts the "
            "state forward by the latency it measures; docs/timing.md)")


def period_accounting(m, fw):
    """Why the firmware stepped fewer periods than the plant integrated, from the two
    records' own counts: (steps, plant periods, [words]); the counted parts and any
    remainder sum to the difference. None when a count is missing."""
    periods, steps = m.get("periods"), fw.get("steps")
    if periods is None or steps is None:
        return None
    t, ft = m.get("timing", {}), fw.get("timing", {})
    sent = t.get("bus", {}).get("states_sent")
    no_state = max(0, periods - sent) if sent is not None else 0
    event = fw.get("trigger", "state") == "state"
    skipped = ft.get("skipped_states", 0) if event else 0
    safe = fw.get("safe_periods", 0)
    parts = []
    if no_state:
        parts.append(f"{no_state} the plant integrated in late wakes without a State of their "
                     "own")
    if skipped:
        parts.append(f"{plural(skipped, 'State')} skipped in backlogs (a newer one was served)")
    if safe:
        parts.append(f"{plural(safe, 'period')} in the firmware's safe state (no step)")
    rest = periods - steps - no_state - skipped - safe
    if rest > 0:
        parts.append(f"{plural(rest, 'State')} not served (lost on the bus, or sent after the "
                     "firmware stopped)")
    elif rest < 0:
        parts.append(f"{-rest} of the safe-state periods were waits without a State")
    return steps, periods, parts


def plural(n, word):
    return f"{n} {word}" + ("" if n == 1 else "s")


def accounting_words(acc):
    steps, periods, parts = acc
    if steps >= periods:
        return f"the firmware stepped {steps} of the plant's {periods} periods"
    return (f"the firmware stepped {steps} of the plant's {periods} periods; of the other "
            f"{periods - steps}: " + ", ".join(parts))


def before_run(design, rtt_p50_s, rtt_p99_s, hold_s, mode, fixed_s):
    """The margin expected before a run: the minimal round trip plus the injected hold
    (which tools/run-hil also tells the firmware, --extra-latency)."""
    p50, p99 = rtt_p50_s + hold_s, rtt_p99_s + hold_s
    comp = compensation_latency_s(mode, fixed_s, hold_s, p50)
    return margin(p50, p99, design["max_latency_s"], comp)
