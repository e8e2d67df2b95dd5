"""tools/internal/timing-check DIR [--check | --overrun-gate] [--quiet]

Reads one real-time run's timing (DIR/firmware.json `timing` block, DIR/metrics.json from
hil-plant, DIR/cyclictest.txt = `cyclictest -q -h N` output of the same boot, and when present
DIR/pingpong.json from vcan-pingpong, DIR/throughput.json, DIR/controller_bench.json), writes
DIR/cyclictest.csv (one latency_us row per sample, for tools/plot --timing) and
DIR/timing_check.json, and prints each figure with its ratio to the reference.

--check applies the CI gates (docs/timing.md) and exits 1 if one fails:
  - heap_allocations_in_loop == 0 over >= 10^4 periods
  - grid accounting, strictly: next_planned - first_planned == (periods + skipped) * T and
    next_planned - T <= last_done < next_planned (no drift)
  - period slots (periods + skipped) within 2 % of the plant's periods (duration x rate)
  - task p99 wake-up latency <= 1.5 x cyclictest p99 (same boot)
--overrun-gate: overrun periods <= 1 % of periods (exit 0, or 1), unless the environment
  cannot give that: if an ideal loop would overrun in > 0.5 % of periods here,
  P(cyclictest latency + task compute >= T) with both distributions from this run
  (cyclictest histogram x DIR/timing.csv compute column), it exits 77 (CTest: skipped) and
  says so. In UML on this VM it does (docs/timing.md).
  - page faults in loop: reported, not gated
Maxima are reported, never gated. Exit: 0 ok, 1 a gate failed, 2 missing/bad input.
"""
import argparse
import json
import os
import sys


def fail_input(msg):
    print(f"timing-check: {msg}", file=sys.stderr)
    sys.exit(2)


def load_json(path, required=True):
    if not os.path.isfile(path):
        if required:
            fail_input(f"{path}: missing")
        return None
    try:
        with open(path) as f:
            return json.load(f)
    except ValueError as e:
        fail_input(f"{path}: not JSON ({e})")


def parse_cyclictest(path):
    """Histogram lines 'US COUNT' and the '# Max Latencies' summary of cyclictest -q -h N."""
    hist, summary = [], {}
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) == 2 and parts[0].isdigit() and parts[1].isdigit():
                us, n = int(parts[0]), int(parts[1])
                if n:
                    hist.append((us, n))
            elif line.startswith("# ") and ":" in line:
                key, _, value = line[2:].partition(":")
                summary[key.strip()] = value.split()
    if not hist:
        fail_input(f"{path}: no histogram lines (was cyclictest run with -h?)")
    total = sum(n for _, n in hist)
    overflows = int(summary.get("Histogram Overflows", ["0"])[0] or 0)
    max_us = int(summary.get("Max Latencies", [str(hist[-1][0])])[0])

    def quantile(q):
        # Same rank as the firmware's histograms: floor(q (n - 1)), 0-based.
        rank = int(q * (total + overflows - 1))
        seen = 0
        for us, n in hist:
            seen += n
            if seen > rank:
                return float(us)
        return float(max_us)

    return {
        "samples": total + overflows,
        "overflows": overflows,
        "min_us": float(hist[0][0]),
        "p50_us": quantile(0.5),
        "p99_us": quantile(0.99),
        "p999_us": quantile(0.999),
        "max_us": float(max_us),
        "mean_us": sum(us * n for us, n in hist) / total,
    }, hist


def ideal_overrun_share(hist, overflows, compute_us, T_us):
    """P(wake latency + compute >= T): cyclictest's latencies, the task's computes."""
    import bisect
    lat, cum = [], []
    total = 0
    for us, n in hist:
        lat.append(us)
        total += n
        cum.append(total)
    total += overflows
    share = 0.0
    for c in compute_us:
        i = bisect.bisect_left(lat, T_us - c)  # first latency >= T - c
        below = cum[i - 1] if i > 0 else 0
        share += (total - below) / total
    return share / len(compute_us)


def read_compute_us(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        k = header.index("compute_ns")
        return [int(line.split(",")[k]) / 1e3 for line in f if line.strip()]


class Report:
    """What a run's check prints (lines) and writes to timing_check.json (out)."""

    def __init__(self, fw_timing, cyclictest):
        self.out = {"firmware": fw_timing, "cyclictest": cyclictest, "checks": [], "ratios": {}}
        self.lines = []

    def fig(self, name, h, unit="us"):
        self.lines.append(f"  {name:<34} p50 {h['p50_us']:9.1f}  p99 {h['p99_us']:9.1f}  "
                          f"p99.9 {h['p999_us']:9.1f}  max {h['max_us']:9.1f} {unit}")

    def check(self, name, ok, detail):
        self.out["checks"].append({"name": name, "ok": bool(ok), "detail": detail})


def write_cyclictest_csv(d, hist):
    with open(os.path.join(d, "cyclictest.csv"), "w") as f:
        f.write("latency_us\n")
        for us, n in hist:
            f.write(f"{us}\n" * n)


def report_loop(rep, t, plant, ct):
    """The firmware loop's figures, the plant's command latency and the task
    over cyclictest ratio; returns the plant's p50 command latency [us] or None."""
    T_us = t["period_target_ns"] / 1e3
    periods, skipped, overruns = t["periods"], t["skipped_periods"], t["overrun_periods"]
    wake = t["wake_latency"]
    rep.lines.append(f"firmware loop: {periods} periods at {T_us:g} us, {overruns} overrun "
                     f"({100 * overruns / max(periods, 1):.2f} %), {skipped} wakes skipped, "
                     f"longest streak {t.get('longest_overrun_streak', '?')}, safe-state "
                     f"entries {t.get('safe_state_entries', '?')} "
                     f"(k = {t['safe_state_after_overruns']})")
    rep.fig("task wake-up latency", wake)
    if ct:
        rep.fig("cyclictest latency (same boot)", ct)
    rep.fig("task compute", t["compute"])
    rep.fig("task period jitter |period - T|", t["period_jitter"])
    rep.fig("round trip cmd -> next state", t["round_trip"])
    pl_p50 = plant.get("timing", {}).get("command_latency_p50_us")
    if pl_p50 is not None:
        rep.lines.append(f"  {'plant: state sent -> command rx':<34} p50 {pl_p50:9.1f}  p99 "
                         f"{plant['timing']['command_latency_p99_us']:9.1f} us")
    if ct:
        ratios = rep.out["ratios"]
        r = wake["p99_us"] / ct["p99_us"] if ct["p99_us"] > 0 else float("inf")
        ratios["wake_p99_task_over_cyclictest"] = r
        ratios["wake_p50_task_over_cyclictest"] = (
            wake["p50_us"] / ct["p50_us"] if ct["p50_us"] > 0 else float("inf"))
        rep.lines.append(f"  ratio task/cyclictest wake-up p99 {r:.2f}, p50 "
                         f"{ratios['wake_p50_task_over_cyclictest']:.2f}")
    return pl_p50


def report_transport(rep, d, t, pl_p50):
    """Transport part of the loop's round trip: (cmd sent -> state c+1 rx) +
    (state c sent -> cmd rx) - T = one-way state + one-way command, both user
    send -> kernel receive; with vcan-pingpong's figures beside it."""
    rtt = t["round_trip"]
    if pl_p50 is None or not rtt["count"]:
        return
    loop_wire = rtt["p50_us"] + pl_p50 - t["period_target_ns"] / 1e3
    rep.out["ratios"]["loop_transport_rtt_p50_us"] = loop_wire
    pp = load_json(os.path.join(d, "pingpong.json"), required=False)
    rep.lines.append(f"  loop transport round trip p50 (rtt + plant latency - T) "
                     f"{loop_wire:.1f} us")
    if pp:
        rep.out["pingpong"] = pp
        rep.fig("vcan-pingpong rtt_user", pp["rtt_user"])
        rep.fig("vcan-pingpong rtt_wire", pp["rtt_wire"])
        rw = loop_wire / pp["rtt_wire"]["p50_us"]
        rep.out["ratios"]["loop_transport_over_pingpong_wire_p50"] = rw
        rep.lines.append(f"  ratio loop transport / ping-pong wire p50 {rw:.2f} (not comparable "
                         f"on vcan: synchronous loopback, docs/timing.md); loop cmd->state "
                         f"p50 / ping-pong user p50 {rtt['p50_us'] / pp['rtt_user']['p50_us']:.2f}")


def report_throughput(rep, d):
    """Lockstep throughput against hil-sim and against raw vcan-pingpong, and
    the controller benchmarks, when the run left their files."""
    tp = load_json(os.path.join(d, "throughput.json"), required=False)
    if tp:
        rep.out["throughput"] = tp
        r = tp["lockstep_sim_s_per_wall_s"] / tp["hil_sim_sim_s_per_wall_s"]
        rep.out["ratios"]["lockstep_over_hil_sim_throughput"] = r
        rep.lines.append(f"  throughput (sim s / wall s): lockstep over vcan0 "
                         f"{tp['lockstep_sim_s_per_wall_s']:.3g}, hil-sim "
                         f"{tp['hil_sim_sim_s_per_wall_s']:.3g}, ratio {r:.3g}")
    b2b = load_json(os.path.join(d, "pingpong_b2b.json"), required=False)
    lm = load_json(os.path.join(d, "lockstep", "metrics.json"), required=False)
    if b2b and lm and lm.get("timing", {}).get("loop_periods_per_s"):
        lp = lm["timing"]["loop_periods_per_s"]
        r = lp / b2b["round_trips_per_s"]
        rep.out["ratios"]["lockstep_periods_over_pingpong_round_trips"] = r
        rep.lines.append(f"  lockstep {lp:.0f} periods/s vs raw vcan-pingpong (back to back, "
                         f"minimal) {b2b['round_trips_per_s']:.0f} round trips/s: ratio {r:.2f} "
                         f"(goal >= 0.85)")
    cb = load_json(os.path.join(d, "controller_bench.json"), required=False)
    if cb:
        rep.out["controller_bench"] = {b["name"]: b["cpu_time"] for b in cb.get("benchmarks", [])
                                       if "Step" in b["name"] or "ControlLaw" in b["name"]}
        for name, ns in rep.out["controller_bench"].items():
            rep.lines.append(f"  controller step {name:<40} {ns:9.1f} ns")


def check_gates(rep, d, fw, t, plant, ct, hist):
    """The CI gates into rep.out["checks"] and the overrun gate's verdict into
    rep.out["overrun_gate"]; returns (overrun share, the ideal loop's overrun
    share here or None)."""
    T_ns = t["period_target_ns"]
    periods, skipped, overruns = t["periods"], t["skipped_periods"], t["overrun_periods"]
    rep.check("heap_allocations_in_loop == 0 over >= 10^4 periods",
              fw["heap_allocations_in_loop"] == 0 and periods >= 10000,
              f"{fw['heap_allocations_in_loop']} allocations over {periods} periods")
    first, nxt, last = t["first_planned_wake_ns"], t["next_planned_wake_ns"], t["last_done_ns"]
    rep.check("grid: next - first == (periods + skipped) * T",
              nxt - first == (periods + skipped) * T_ns,
              f"{nxt - first} ns vs ({periods} + {skipped}) x {T_ns}")
    rep.check("grid: next - T <= last_done < next", nxt - T_ns <= last < nxt,
              f"last_done - next = {last - nxt} ns")
    slots, n_plant = periods + skipped, plant["periods"]
    rep.check("period slots within 2 % of the plant's duration x rate",
              abs(slots - n_plant) <= 0.02 * n_plant, f"{slots} slots vs {n_plant} plant periods")
    share = overruns / max(periods, 1)
    env = None
    trace = os.path.join(d, "timing.csv")
    if ct and os.path.isfile(trace):
        env = ideal_overrun_share(hist, ct["overflows"], read_compute_us(trace), T_ns / 1e3)
        rep.out["ratios"]["ideal_overrun_share"] = env
        rep.lines.append(f"  ideal loop's overrun share here, P(cyclictest latency + task "
                         f"compute >= T) {100 * env:.2f} %; task {100 * share:.2f} %")
    env_limited = env is not None and env > 0.005
    rep.out["overrun_gate"] = ("environment-limited" if env_limited
                               else "pass" if share <= 0.01 else "fail")
    wake = t["wake_latency"]
    if ct:
        rep.check("task p99 wake-up <= 1.5 x cyclictest p99",
                  wake["p99_us"] <= 1.5 * ct["p99_us"],
                  f"{wake['p99_us']:.1f} us vs 1.5 x {ct['p99_us']:.1f} us")
    else:
        rep.check("cyclictest output present", False,
                  f"{os.path.join(d, 'cyclictest.txt')} missing")
    # Page faults in the loop are reported, not gated: under UML they were 133-204 per run
    # with --rt (mlockall ok), not stable enough for a bound (docs/timing.md).
    return share, env


def verdict(args, rep, share, env):
    """The exit status for --overrun-gate, --check or neither, with its lines."""
    if args.overrun_gate:
        msg = f"overrun periods {100 * share:.2f} % (gate 1 %)"
        if rep.out["overrun_gate"] == "environment-limited":
            print(f"timing-check: SKIPPED {msg}: an ideal loop with this task's compute would "
                  f"overrun in {100 * env:.2f} % of periods here (cyclictest latency + compute "
                  f">= T), so the 1 % gate cannot be met in this environment")
            return 77
        print(f"timing-check: {'ok' if share <= 0.01 else 'FAIL'} {msg}")
        return 0 if share <= 0.01 else 1
    if args.check:
        bad = [c for c in rep.out["checks"] if not c["ok"]]
        for c in rep.out["checks"]:
            print(f"  {'ok  ' if c['ok'] else 'FAIL'} {c['name']}: {c['detail']}")
        if bad:
            print(f"timing-check: {len(bad)} gate(s) failed", file=sys.stderr)
            return 1
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--overrun-gate", action="store_true")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args()
    d = args.dir
    fw = load_json(os.path.join(d, "firmware.json"))
    plant = load_json(os.path.join(d, "metrics.json"))
    t = fw.get("timing")
    if not isinstance(t, dict):
        fail_input(f"{d}/firmware.json: no timing block (not a --realtime run?)")
    ct_path = os.path.join(d, "cyclictest.txt")
    ct, hist = parse_cyclictest(ct_path) if os.path.isfile(ct_path) else (None, None)
    if ct:
        write_cyclictest_csv(d, hist)

    rep = Report(t, ct)
    pl_p50 = report_loop(rep, t, plant, ct)
    report_transport(rep, d, t, pl_p50)
    report_throughput(rep, d)
    rep.lines.append(f"  heap allocations in loop {fw['heap_allocations_in_loop']}, page faults "
                     f"in loop {fw['page_faults_in_loop']} (rt: mlockall {fw['rt_memory_locked']}, "
                     f"FIFO {fw['rt_sched_fifo']})")
    share, env = check_gates(rep, d, fw, t, plant, ct, hist)

    with open(os.path.join(d, "timing_check.json"), "w") as f:
        json.dump(rep.out, f, indent=1)
    if not args.quiet:
        print("\n".join(rep.lines))
    return verdict(args, rep, share, env)
