#!/usr/bin/python3
"""tools/results builds its page from fixture JSON and says what is missing:

  - a tree with hil-sim, demo (one real-time run), controller_bench and build/mcu inputs:
    exit 0, the page holds their figures (RMS, latency, flash, instructions beside the
    budget tests/qemu asserts), machine / load / commit lines, and names bench-loop,
    mcu-m3 and hil-tests as missing, on the page and on stderr; the JSON page holds the
    same figures;
  - --strict on that tree: exit 1, page still written;
  - an empty tree: exit 1, a message naming every input and its command, nothing written;
  - tools/internal/size-report-json turns size-report's record lines into the JSON it reads.

  results_test.py --root SOURCE_DIR
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

FAILED = []


def check(ok, what):
    print(f"{'ok  ' if ok else 'FAIL'} {what}")
    if not ok:
        FAILED.append(what)


def put(path, doc):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        if isinstance(doc, str):
            f.write(doc)
        else:
            json.dump(doc, f)


def metrics(rms, peak, sat, **extra):
    return dict(rms_error_after_5s_rad=rms, peak_abs_tau_Nm=peak, T_Nm=12.0,
                saturated_fraction=sat, duration_s=60.0, periods=60000, **extra)


def fixture(d, root):
    put(f"{d}/results-sim/example2-spsd/metrics.json", metrics(5.711e-3, 9.891, 0.0))
    put(f"{d}/demo/spsd-lockstep/metrics.json", metrics(5.712e-3, 9.891, 0.0))
    rt = f"{d}/demo/spsd-realtime"
    put(f"{rt}/metrics.json", metrics(7.5e-3, 10.2, 0.0, timing={
        "command_latency_p50_us": 612.0, "command_latency_p99_us": 987.0}))
    put(f"{rt}/firmware.json", {"trigger": "state", "latency_compensation": "measured",
                                "timing": {"periods": 20000, "overrun_periods": 3}})
    put(f"{d}/bench/controller_bench.json", {
        "context": {"date": "2026-01-01T00:00:00", "num_cpus": 2, "load_avg": [0.5, 0.4, 0.3],
                    "library_build_type": "release"},
        "benchmarks": [{"name": "BM_HilSimLogOverhead/2/real_time", "real_time": 188.0,
                        "cpu_time": 122.0, "time_unit": "ms", "log_over_engine": 1.387}]})
    put(f"{d}/demo/demo_table.txt", "run  check\nSP-SD (real time)  held: fixture verdict\n")
    records = ("image hil-mcu-sil-float 43748 6044 2656 8192\n"
               "hil-mcu-sil-float cost control_step scalar=float instructions min=347 "
               "mean=366 max=373 steps=5000\n")
    r = subprocess.run(["/usr/bin/python3", f"{root}/tools/internal/size-report-json", "--out",
                        f"{d}/mcu/size-report.json", "--build", "build/mcu", "--flash-budget",
                        "65536", "--ram-budget", "16384", "--status", "0",
                        "--image-args", "duration=0.5 rows=0"], input=records, text=True)
    check(r.returncode == 0, "size-report-json exit 0 on size-report's lines")
    sizes = json.load(open(f"{d}/mcu/size-report.json"))
    im = sizes["images"]["hil-mcu-sil-float"]
    check(im["flash_B"] == 43748 and im["instructions"]["control_step"]["mean"] == 366,
          "size-report.json holds flash and the control step's mean")


def results(root, *args):
    return subprocess.run([f"{root}/tools/results"] + list(args), stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True)


def check_page(text, err):
    for want, what in (("5.711e-03 rad", "hil-sim RMS"), ("612 µs", "real-time latency p50"),
                       ("42.7 KiB (43748 B)", "flash"), ("347 / 366 / 373", "instructions"),
                       ("mean ≤ 400", "the instruction budget tests/qemu asserts"),
                       ("held: fixture verdict", "the demo's own table"),
                       ("- machine: ", "machine line"), ("load average", "load line"),
                       ("commit ", "commit"), ("3 of 20000 periods", "overruns"),
                       ("log_over_engine 1.387", "a benchmark counter"),
                       ("load average 0.50, 0.40, 0.30 at the run", "the benchmark's load")):
        check(want in text, f"page shows {what} ({want!r})")
    for name in ("bench-loop", "mcu-m3", "hil-tests"):
        check(f"| {name} |" in text and "**missing**" in text, f"page marks {name} missing")
        check(f"missing input {name}" in err, f"stderr names {name} as missing")
    check("missing input demo" not in err, "stderr does not call a found input missing")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", required=True)
    root = ap.parse_args().root
    with tempfile.TemporaryDirectory() as d:
        fixture(f"{d}/in", root)
        r = results(root, "--from", f"{d}/in", "--out", f"{d}/page/results.md")
        check(r.returncode == 0, "exit 0 with inputs" +
              ("" if r.returncode == 0 else f" (got {r.returncode}: {r.stderr[-300:]})"))
        text = open(f"{d}/page/results.md").read() if r.returncode == 0 else ""
        check_page(text, r.stderr)
        if r.returncode == 0:
            doc = json.load(open(f"{d}/page/results.json"))
            check(set(doc["missing"]) == {"bench-loop", "mcu-m3", "hil-tests"},
                  "JSON lists the missing")
            check(doc["inputs"]["hil-sim"][0]["data"]["rms_error_after_5s_rad"] == 5.711e-3,
                  "JSON holds the hil-sim figure")
        r = results(root, "--from", f"{d}/in", "--out", f"{d}/strict/results.md", "--strict")
        check(r.returncode == 1 and os.path.isfile(f"{d}/strict/results.md"),
              "--strict: exit 1 with an input missing, page written")
        os.makedirs(f"{d}/empty")
        r = results(root, "--from", f"{d}/empty", "--out", f"{d}/none/results.md")
        check(r.returncode == 1, "no input: exit 1")
        check(not os.path.exists(f"{d}/none"), "no input: nothing written")
        check("no input found" in r.stderr and "tools/demo" in r.stderr and
              "tools/size-report" in r.stderr, "no input: the message names the commands")
    print(f"{len(FAILED)} check(s) failed" if FAILED else "all checks passed")
    return 1 if FAILED else 0


if __name__ == "__main__":
    sys.exit(main())
