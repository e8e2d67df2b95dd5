"""The text of docs/results.md and docs/results.json (tools/results; hilbench/results.py
collects the inputs)."""
import datetime
import json
import os
import platform
import re
import subprocess

# The instruction budgets tests/qemu asserts ("--max SCALAR.FIGURE=N" in its CMakeLists.txt).
BUDGET = re.compile(r"--max (\w+)\.(\w+)=(\d+)")


def utc(t):
    return datetime.datetime.fromtimestamp(t, datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def git(root, *args):
    r = subprocess.run(["git", "-C", root] + list(args), stdout=subprocess.PIPE,
                       stderr=subprocess.DEVNULL, text=True)
    return r.stdout.strip() if r.returncode == 0 else ""


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def tree_commit(d):
    """The commit the git work tree holding directory d is at now ("" outside one)."""
    while d and not os.path.isdir(d):
        d = os.path.dirname(d)
    return git(d, "rev-parse", "--short=12", "HEAD") if d else ""


def machine(root):
    """Where, when and at which commit the page is generated."""
    commit = git(root, "rev-parse", "--short=12", "HEAD") or "unknown"
    if git(root, "status", "--porcelain", "--untracked-files=no"):
        commit += " (with uncommitted changes)"
    u = platform.uname()
    return {"date": utc(datetime.datetime.now().timestamp()), "commit": commit,
            "uname": f"{u.system} {u.release} {u.machine}", "cpu": cpu_model(),
            "cores": os.cpu_count(), "loadavg": list(os.getloadavg())}


def num(v, spec=".4g", unit=""):
    return "n/a" if v is None else f"{v:{spec}}" + (f" {unit}" if unit else "")


def rad(v):
    """An error figure [rad]: 4 significant digits, in e-notation below 0.01."""
    if v is None:
        return "n/a"
    return (f"{v:.4g}" if abs(v) >= 1e-2 or v == 0 else f"{v:.3e}") + " rad"


def pct(v, spec=".2f"):
    return "n/a" if v is None else f"{100 * v:{spec}} %"


def shown(path, root):
    """path relative to the repository when it lies inside it."""
    p = os.path.abspath(path)
    return os.path.relpath(p, root) if p.startswith(root + os.sep) else p


def table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return out


def closed_loop_row(what, m):
    return (what, rad(m.get("rms_error_after_5s_rad")),
            num(m.get("peak_abs_tau_Nm"), ".4g") + " / " + num(m.get("T_Nm"), "g", "N·m"),
            pct(m.get("saturated_fraction")), num(m.get("duration_s"), "g", "s"))


def section_sim(got, root):
    runs = got["hil-sim"]
    if not runs:
        return []
    head = ("run", "RMS x̄ after 5 s", "peak abs τ / T", "saturated", "duration")
    out = ["## Offline closed loop (hil-sim)", "",
           "The reference the bus runs are compared with (one process, no bus; "
           "`hil-sim SCENARIO --out DIR`).", ""]
    out += table(head, [closed_loop_row(r["what"], r["data"]) for r in runs])
    return out + [""]


def section_demo(got, root):
    demo = got["demo"]
    if not demo:
        return []
    out = ["## Demo (tools/demo)", "", f"From `{shown(demo['dir'], root)}`.", ""]
    out += table(("run", "RMS x̄ after 5 s", "peak abs τ / T", "saturated", "duration"),
                 [closed_loop_row(r["what"], r["data"]) for r in demo["runs"]])
    if demo["table"]:
        out += ["", "The demo's own table (`demo_table.txt`, its checks and verdicts):", "",
                "```", demo["table"].rstrip(), "```"]
    return out + [""]


def realtime_rows(f):
    def us(v):
        return "n/a" if v is None else f"{v:.0f} µs"
    run = (f"{f.get('scenario')}, {num(f.get('control_rate_hz'), 'g', 'Hz')}, "
           f"{num(f.get('duration_s'), 'g', 's')}")
    rows = [("scenario, rate, duration", run),
            ("trigger / latency compensation", f"{f['trigger']} / {f['compensation']}"),
            ("State → Command latency p50 / p99 / p99.9 / max",
             " / ".join(us(f[f"latency_{q}_us"]) for q in ("p50", "p99", "p999", "max"))),
            ("overruns", f"{f['overrun_periods']} of {f['overrun_base']} periods "
                         f"({pct(f['overrun_share'])}, counted by the {f['overrun_counted_by']})"),
            ("safe-state entries (periods)", f"{f['safe_state_entries']} ({f['safe_periods']})"),
            ("RMS x̄ after 5 s (hil-sim's, same scenario and rate)",
             f"{rad(f['rms_after_5s_rad'])} ({rad(f.get('lockstep_rms_after_5s_rad'))})"),
            ("saturated", pct(f["saturated_fraction"], ".3f"))]
    if "gates_failed" in f:
        rows.append(("realtime-report gates failed", ", ".join(f["gates_failed"]) or "none"))
    return rows


def section_realtime(got, root):
    if not got["realtime"]:
        return []
    out = ["## Real-time runs over the bus", "",
           "Real time depends on the machine's load (docs/troubleshooting.md): each figure "
           "holds for the run below, not in general.", ""]
    for r in got["realtime"]:
        out += [f"### `{shown(r['dir'], root)}` (file date {utc(r['mtime'])})", ""]
        out += table(("figure", "value"), realtime_rows(r["data"])) + [""]
    return out


def section_hil_tests(got, root):
    h = got.get("hil-tests")
    if not h:
        return []
    return ["## The HIL tests' figures (tools/test, vcan0 step)", "",
            f"`{shown(h['path'], root)}` (file date {utc(h['mtime'])}), as tests/hil printed "
            "them: lockstep throughput and bit-identity, the real-time acceptance and its gates.",
            "", "```", h["data"].rstrip(), "```", ""]


def budgets(root):
    """{(scalar, figure): budget} from tests/qemu/CMakeLists.txt."""
    try:
        with open(os.path.join(root, "tests/qemu/CMakeLists.txt")) as f:
            text = f.read()
    except OSError:
        return {}
    return {(s, fig): int(n) for s, fig, n in BUDGET.findall(text)}


def mcu_tables(tree, limits):
    d = tree["data"]
    sizes, costs = [], []
    for name, im in sorted(d["images"].items()):
        used = im.get("stack_used_B")
        sizes.append((name, f"{im['flash_B'] / 1024:.1f} KiB ({im['flash_B']} B)",
                      f"{im['static_ram_B']} B",
                      f"{'not run' if used is None else used} / {im['stack_region_B']} B"))
        for fig, c in sorted(im.get("instructions", {}).items()):
            limit = limits.get((c["scalar"].split("-")[0], fig)) if tree["name"] == "mcu" else None
            costs.append((name, fig, f"{c['min']} / {c['mean']} / {c['max']}", c["steps"],
                          "—" if limit is None else f"mean ≤ {limit}"))
    return sizes, costs


def section_mcu(got, root):
    if not got["mcu"]:
        return []
    out = ["## MCU images (tools/size-report)", ""]
    limits = budgets(root)
    for tree in got["mcu"]:
        d = tree["data"]
        sizes, costs = mcu_tables(tree, limits)
        out += [f"### {tree['what']}", "",
                f"From `{shown(tree['path'], root)}` (file date {utc(tree['mtime'])}, build tree "
                f"`{d.get('build_dir')}`); budgets per image: flash ≤ "
                f"{d['flash_budget_B'] // 1024} KiB, static RAM ≤ {d['ram_budget_B'] // 1024} "
                f"KiB, stack within its region; size-report status {d.get('status')}.", ""]
        out += table(("image", "flash", "static RAM", "stack used / region"), sizes) + [""]
        if costs:
            out += [f"Instructions per control step and per task period (QEMU `-icount shift=0`, "
                    f"image arguments `{d.get('image_args')}`; the budgets tests/qemu asserts):",
                    ""]
            out += table(("image", "figure", "min / mean / max", "steps", "test budget"),
                         costs) + [""]
    return out


def bench_rows(b, with_controller_bench):
    rows = []
    fw = b.get("firmware") or {}
    for key, what in (("wake_latency", "task wake-up latency"), ("compute", "task compute"),
                      ("round_trip", "round trip Command → next State")):
        h = fw.get(key)
        if h:
            rows.append((what, f"p50 {h['p50_us']:.1f} / p99 {h['p99_us']:.1f} µs"))
    ct = b.get("cyclictest")
    if ct:
        rows.append(("cyclictest (same boot)",
                     f"p50 {ct['p50_us']:.1f} / p99 {ct['p99_us']:.1f} µs"))
    for k, v in sorted((b.get("ratios") or {}).items()):
        rows.append((k, num(v, ".3g")))
    for k, v in sorted((b.get("controller_bench") or {}).items() if with_controller_bench else []):
        rows.append((f"controller step {k} (host, Google Benchmark)", f"{v:.1f} ns"))
    for c in b.get("checks", []):
        rows.append((f"gate: {c['name']}", ("ok: " if c["ok"] else "FAILED: ") + c["detail"]))
    return rows


def section_bench(got, root):
    b = got["bench-loop"]
    if not b:
        return []
    out = ["## Loop timing (tools/bench-loop)", "",
           f"From `{shown(b['path'], root)}` (file date {utc(b['mtime'])}; docs/timing.md says "
           "what each figure is).", ""]
    if b.get("exit_codes"):
        ok = all(part.endswith("=0") for part in b["exit_codes"].split())
        out += [f"The real-time run's exit codes: `{b['exit_codes']}`" +
                ("." if ok else " — the run failed (README, exit codes: 5 is a firmware "
                 "in its safe state for more than `--max-safe-share` of its periods, or an "
                 "incomplete record); its figures are those of a failed run."), ""]
    # One figure per quantity: the controller steps come from the controller-bench input
    # when there is one.
    rows = bench_rows(b["data"], not got.get("controller-bench"))
    return out + table(("figure", "value"), rows) + [""]


STANDARD_KEYS = {"name", "family_index", "per_family_instance_index", "run_name", "run_type",
                 "repetitions", "repetition_index", "threads", "iterations", "real_time",
                 "cpu_time", "time_unit", "label", "aggregate_name", "aggregate_unit"}


def counters(b):
    return ", ".join(f"{k} {v:.4g}" for k, v in b.items()
                     if k not in STANDARD_KEYS and isinstance(v, (int, float)))


def section_controller_bench(got, root):
    c = got.get("controller-bench")
    if not c:
        return []
    d, ctx = c["data"], c["data"].get("context", {})
    load = ", ".join(f"{x:.2f}" for x in ctx.get("load_avg", []))
    out = ["## Host benchmarks (tests/bench/controller_bench)", "",
           f"From `{shown(c['path'], root)}`: run {ctx.get('date')}, {ctx.get('num_cpus')} CPUs, "
           f"load average {load or 'not recorded'} at the run, benchmark library built "
           f"{ctx.get('library_build_type', '?')}. Wall-clock figures move with the load; "
           "`log_over_engine` is hil-sim's time with log.csv over its engine alone (goal ≤ 1.3 "
           "idle, docs/sweep.md).", ""]
    rows = [(b["name"], f"{b['real_time']:.4g} / {b['cpu_time']:.4g} {b['time_unit']}",
             counters(b) or "—", b.get("label", "")) for b in d["benchmarks"]]
    return out + table(("benchmark", "time real / CPU", "counters", "what"), rows) + [""]


def header(meta, got, missing, inputs, root):
    load = ", ".join(f"{x:.2f}" for x in meta["loadavg"])
    out = ["# Measured results", "",
           "Generated by `tools/results` from the JSON that the runs below left behind; do not "
           "edit it by hand. Regenerate: run the commands of the inputs table, then "
           "`tools/results --run-sim` (docs/results.json holds the same figures).", "",
           f"- generated: {meta['date']}, at commit {meta['commit']} (each input's tree and the "
           "commit it is at now: the inputs table; a build tree does not record the commit it "
           "was built from)",
           f"- this page: `{meta.get('command', 'tools/results')}`",
           f"- machine: {meta['uname']}, {meta['cpu']}, {meta['cores']} cores",
           f"- load average (1, 5, 15 min) when generated: {load}; the inputs do not record the "
           "load they ran under (controller_bench's does), so real-time figures are as loaded "
           "as their run was", "",
           "## Inputs", ""]
    rows = []
    for key, cmd in inputs.items():
        paths = where(key, got)
        state = "; ".join(f"`{shown(p, root)}` ({utc(t)})" for p, t in paths) if paths \
            else "**missing**"
        # A size report names its build tree: the commit is that tree's, not the report's.
        dirs = [t["data"].get("build_dir") or os.path.dirname(t["path"]) for t in got["mcu"]
                if t["name"] == key] or [os.path.dirname(p) for p, _ in paths]
        trees = sorted({tree_commit(os.path.abspath(d)) for d in dirs} - {""})
        if trees:
            state += "; its tree now at " + ", ".join(trees)
        rows.append((key, f"`{cmd}`", state))
    out += table(("input", "written by", "found (file date; the tree's commit)"), rows) + [""]
    if missing:
        out += ["Missing here, so absent from this page: " + ", ".join(missing) +
                " (run the command beside each, then tools/results again).", ""]
    return out


def where(key, got):
    """(path, mtime) of every file behind input key."""
    if key in ("mcu", "mcu-m3"):
        return [(t["path"], t["mtime"]) for t in got["mcu"] if t["name"] == key]
    v = got.get(key)
    if not v:
        return []
    if key == "demo":
        return [(r["path"], r["mtime"]) for r in v["runs"]]
    if isinstance(v, dict):
        return [(v["path"], v["mtime"])]
    return [(r["path"], r["mtime"]) for r in v]


def render(meta, got, missing, inputs, root):
    out = header(meta, got, missing, inputs, root)
    for section in (section_sim, section_demo, section_realtime, section_hil_tests,
                    section_mcu, section_bench, section_controller_bench):
        out += section(got, root)
    return "\n".join(out).rstrip() + "\n"


def to_json(meta, got, missing, inputs):
    def strip(v):
        if isinstance(v, dict):
            return {k: strip(x) for k, x in v.items() if k != "mtime"} | (
                {"file_date": utc(v["mtime"])} if "mtime" in v else {})
        if isinstance(v, list):
            return [strip(x) for x in v]
        return v
    doc = {"meta": meta, "missing": {k: inputs[k] for k in missing}, "inputs": strip(got)}
    return json.dumps(doc, indent=1) + "\n"
