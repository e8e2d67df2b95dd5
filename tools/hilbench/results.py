"""tools/results: docs/results.md and docs/results.json, the project's one page of measured
figures, built from the JSON that earlier runs left behind (code: hilbench/results*.py).

  tools/results [--from DIR ...] [--out FILE.md] [--json FILE] [--run-sim] [--strict]

Each --from DIR (default: the repository's out/ and build/) is searched for these inputs
(INPUTS below names the command that writes each):
  DIR/results-sim/NAME/metrics.json      hil-sim runs of the paper's scenarios (--run-sim)
  DIR/demo/{spsd-lockstep,z00-lockstep,spsd-realtime}/metrics.json, DIR/demo/demo_table.txt
                                         tools/demo
  DIR/*/ and DIR/*/*/ holding firmware.json with a timing block: real-time runs
                                         (tools/run-hil SCENARIO --realtime --out DIR/NAME;
                                         tools/test: DIR/host/tests/hil/realtime_out/*)
  DIR/host/hil_test_report.txt           the HIL tests' own figures (tools/test's vcan step)
  DIR/bench-loop/timing_check.json       tools/bench-loop
  DIR/bench/controller_bench.json        controller_bench's Google Benchmark JSON (--run-bench)
  DIR/mcu/size-report.json, DIR/mcu-m3/size-report.json
                                         tools/size-report build/mcu (tools/test runs it)
The first DIR holding an input wins. The page states the machine (uname, CPU, cores), the
load average when it was generated (of the inputs only controller_bench records its own),
each input's file date and its tree's commit, the date and the git commit; every missing
input is listed with the command that writes it, on the page and on stderr.

--run-sim   first runs hil-sim on the paper's scenarios into the first DIR's results-sim/
            (seconds; build/host/bin/hil-sim must exist)
--run-bench first runs build/host/tests/bench/controller_bench into the first DIR's
            bench/controller_bench.json (~5 s; its JSON records the date and load average)
--strict    exit 1 when any input is missing (the page is still written)
Exit codes: 0 the page was written; 1 no input found (nothing written), an output could not
be written, a hil-sim or benchmark run failed, or --strict and an input is missing; 2 bad arguments.
"""
import argparse
import glob
import json
import os
import subprocess
import sys

from . import results_page
from .realtime_report import figures as realtime_figures

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# (name, scenario, hil-sim flags, what it shows) of the offline reference runs.
SIM_RUNS = [
    ("example1", "scenarios/paper/example1.toml", [], "Example 1, SP-SD, 10 kHz, 100 s"),
    ("example1-1khz", "scenarios/paper/example1.toml", ["--rate", "1000"],
     "Example 1 at 1 kHz"),
    ("example2-spsd", "scenarios/paper/example2_spsd.toml", [], "Example 2, SP-SD, 1 kHz"),
    ("example2-spsd-latency", "scenarios/paper/example2_spsd.toml", ["--latency", "0.0008"],
     "Example 2, SP-SD, 1 kHz + 0.8 ms latency"),
    ("example2-z00", "scenarios/paper/example2_z00.toml", [], "Example 2, Z00, 1 kHz"),
]
DEMO_RUNS = [("spsd-lockstep", "SP-SD, lockstep"), ("z00-lockstep", "Z00, lockstep"),
             ("spsd-realtime", "SP-SD, real time (compensated)")]
HIL_REPORT = os.path.join("host", "hil_test_report.txt")
REALTIME_TESTS = os.path.join("host", "tests", "hil", "realtime_out")
MCU_TREES = [("mcu", "STM32F405 (Cortex-M4F), build/mcu"),
             ("mcu-m3", "STM32F205 (Cortex-M3, no FPU), build/mcu-m3")]

INPUTS = {
    "hil-sim": "tools/results --run-sim (hil-sim on scenarios/paper/*.toml)",
    "demo": "tools/demo (writes out/demo)",
    "realtime": "tools/run-hil SCENARIO --realtime --out out/NAME (tools/demo runs one; "
                "tools/test leaves build/host/tests/hil/realtime_out)",
    "hil-tests": "tools/test (its vcan0 step writes build/host/hil_test_report.txt)",
    "bench-loop": "tools/bench-loop (writes out/bench-loop/timing_check.json)",
    "controller-bench": "tools/results --run-bench (build/host/tests/bench/controller_bench "
                        "--benchmark_out=out/bench/controller_bench.json "
                        "--benchmark_out_format=json)",
    "mcu": "tools/size-report build/mcu (tools/test's qemu tests run it)",
    "mcu-m3": "tools/size-report --image-args \"duration=0.5 rows=0 peer_wait=0.05\" "
              "build/mcu-m3 (tools/test runs it)",
}


def read_json(path):
    """The parsed file, or None when it is absent or not JSON (reported by the caller)."""
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def read_text(path):
    with open(path, errors="replace") as f:
        return f.read()


def found(path, data, **extra):
    """An input record: where it was found, its file date, its data."""
    return dict(extra, path=path, mtime=os.path.getmtime(path), data=data)


def first(roots, rel):
    """(path, parsed JSON) of the first ROOT/rel that parses, or (None, None)."""
    for r in roots:
        p = os.path.join(r, rel)
        data = read_json(p)
        if data is not None:
            return p, data
    return None, None


def collect_sim(roots):
    runs = []
    for name, _, _, what in SIM_RUNS:
        p, m = first(roots, os.path.join("results-sim", name, "metrics.json"))
        if m is not None:
            runs.append(found(p, m, name=name, what=what))
    return runs


def collect_demo(roots):
    """The demo's runs from the first DIR/demo that holds any, and its table text."""
    for r in roots:
        d = os.path.join(r, "demo")
        runs = []
        for name, what in DEMO_RUNS:
            p = os.path.join(d, name, "metrics.json")
            m = read_json(p)
            if m is not None:
                runs.append(found(p, m, name=name, what=what))
        if runs:
            table = os.path.join(d, "demo_table.txt")
            text = open(table).read() if os.path.isfile(table) else None
            return {"dir": d, "runs": runs, "table": text}
    return None


def is_realtime_dir(d):
    fw = read_json(os.path.join(d, "firmware.json"))
    return (isinstance(fw, dict) and isinstance(fw.get("timing"), dict) and
            read_json(os.path.join(d, "metrics.json")) is not None)


def collect_realtime(roots):
    """Every real-time run directory one or two levels under each DIR and under
    DIR/host/tests/hil/realtime_out (what tools/test's real-time acceptance leaves)."""
    runs, seen = [], set()
    for r in roots:
        for d in sorted(p for base in (r, os.path.join(r, REALTIME_TESTS))
                        for p in glob.glob(os.path.join(base, "*")) +
                        glob.glob(os.path.join(base, "*", "*"))):
            real = os.path.realpath(d)
            # A bench-loop directory is its own section (timing_check.json).
            if (real in seen or not os.path.isdir(d) or not is_realtime_dir(d) or
                    os.path.isfile(os.path.join(d, "timing_check.json"))):
                continue
            seen.add(real)
            f = realtime_figures(d)
            m = read_json(os.path.join(d, "metrics.json"))
            f.update({k: m.get(k) for k in ("scenario", "control_rate_hz", "duration_s")})
            # run-hil --realtime writes DIR/lockstep-reference; the tests, a sibling sim-NAME.
            ref = (read_json(os.path.join(d, "lockstep-reference", "metrics.json")) or
                   read_json(os.path.join(os.path.dirname(d), "sim-" + os.path.basename(d),
                                          "metrics.json")) or {})
            f["lockstep_rms_after_5s_rad"] = ref.get("rms_error_after_5s_rad")
            report = read_json(os.path.join(d, "realtime_report.json"))
            if report is not None:
                f["gates_failed"] = report.get("gates_failed")
            runs.append(found(os.path.join(d, "metrics.json"), f, dir=d))
    return runs


def collect_mcu(roots):
    trees = []
    for name, what in MCU_TREES:
        p, data = first(roots, os.path.join(name, "size-report.json"))
        if data is not None and isinstance(data.get("images"), dict):
            trees.append(found(p, data, name=name, what=what))
    return trees


def exit_codes(path):
    """The run's exit_codes line beside path ("plant=N firmware=N"), or None."""
    try:
        with open(os.path.join(os.path.dirname(path), "exit_codes")) as f:
            return f.read().strip() or None
    except OSError:
        return None


def collect(roots):
    """Every input found under roots, and the names of those missing."""
    p, bench = first(roots, os.path.join("bench-loop", "timing_check.json"))
    cp, cb = first(roots, os.path.join("bench", "controller_bench.json"))
    hp = next((os.path.join(r, HIL_REPORT) for r in roots
               if os.path.isfile(os.path.join(r, HIL_REPORT))), None)
    got = {
        "hil-sim": collect_sim(roots),
        "demo": collect_demo(roots),
        "realtime": collect_realtime(roots),
        "hil-tests": found(hp, read_text(hp)) if hp else None,
        "bench-loop": found(p, bench, exit_codes=exit_codes(p)) if bench is not None else None,
        "controller-bench": found(cp, cb) if isinstance(cb, dict) and cb.get("benchmarks")
        else None,
        "mcu": collect_mcu(roots),
    }
    missing = [k for k in ("hil-sim", "demo", "realtime", "hil-tests", "bench-loop",
                           "controller-bench")
               if not got[k]]
    have_trees = {t["name"] for t in got["mcu"]}
    missing += [name for name, _ in MCU_TREES if name not in have_trees]
    return got, missing


def run_sim(root_dir):
    """hil-sim's runs of SIM_RUNS into root_dir/results-sim; False when one fails."""
    sim = os.path.join(os.environ.get("HIL_BIN", os.path.join(ROOT, "build/host/bin")), "hil-sim")
    if not os.access(sim, os.X_OK):
        print(f"results: {sim} not found (build it: cmake --build --preset host --target "
              "hil-sim)", file=sys.stderr)
        return False
    for name, scenario, flags, _ in SIM_RUNS:
        out = os.path.join(root_dir, "results-sim", name)
        cmd = [sim, os.path.join(ROOT, scenario), "--out", out, "--quiet"] + flags
        if subprocess.run(cmd, stdout=subprocess.DEVNULL).returncode != 0:
            print(f"results: {' '.join(cmd)} failed", file=sys.stderr)
            return False
    return True


def run_bench(root_dir):
    """controller_bench's JSON into root_dir/bench; False when it fails."""
    exe = os.path.join(ROOT, "build/host/tests/bench/controller_bench")
    if not os.access(exe, os.X_OK):
        print(f"results: {exe} not found (build it: cmake --build --preset host --target "
              "controller_bench)", file=sys.stderr)
        return False
    out = os.path.join(root_dir, "bench")
    os.makedirs(out, exist_ok=True)
    cmd = [exe, "--benchmark_min_time=0.1", "--benchmark_out_format=json",
           "--benchmark_out=" + os.path.join(out, "controller_bench.json")]
    if subprocess.run(cmd, stdout=subprocess.DEVNULL).returncode != 0:
        print(f"results: {' '.join(cmd)} failed", file=sys.stderr)
        return False
    return True


def write(path, text):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path + ".part", "w") as f:
        f.write(text)
    os.replace(path + ".part", path)


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="tools/results", description=__doc__.split("\n")[0],
                                 epilog=__doc__.split("\n\n", 1)[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--from", dest="roots", action="append", metavar="DIR",
                    help="where to look for inputs (repeatable; default out/ and build/)")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs/results.md"), metavar="FILE.md",
                    help="the page (default docs/results.md)")
    ap.add_argument("--json", metavar="FILE",
                    help="the figures as JSON (default: the page's name with .json)")
    ap.add_argument("--run-sim", action="store_true",
                    help="run hil-sim on the paper's scenarios first (into DIR/results-sim)")
    ap.add_argument("--run-bench", action="store_true",
                    help="run controller_bench first (into DIR/bench/controller_bench.json)")
    ap.add_argument("--strict", action="store_true", help="exit 1 when an input is missing")
    return ap.parse_args(argv)


def main(argv=None):
    a = parse_args(argv)
    roots = a.roots or [os.path.join(ROOT, "out"), os.path.join(ROOT, "build")]
    if (a.run_sim and not run_sim(roots[0])) or (a.run_bench and not run_bench(roots[0])):
        return 1
    got, missing = collect(roots)
    if all(not v for v in got.values()):
        print("results: no input found under " + ", ".join(roots) + "; nothing written. "
              "Each input and the command that writes it:", file=sys.stderr)
        for k, cmd in INPUTS.items():
            print(f"  {k}: {cmd}", file=sys.stderr)
        return 1
    meta = results_page.machine(ROOT)
    meta["roots"] = roots
    meta["command"] = "tools/results " + " ".join(argv if argv is not None else sys.argv[1:])
    json_path = a.json or os.path.splitext(a.out)[0] + ".json"
    try:
        write(a.out, results_page.render(meta, got, missing, INPUTS, ROOT))
        write(json_path, results_page.to_json(meta, got, missing, INPUTS))
    except OSError as e:
        print(f"results: {e}", file=sys.stderr)
        return 1
    print(f"results: wrote {a.out} and {json_path}")
    for k in missing:
        print(f"results: missing input {k}: {INPUTS[k]}", file=sys.stderr)
    return 1 if a.strict and missing else 0
