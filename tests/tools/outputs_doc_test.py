#!/usr/bin/python3
"""docs/outputs.md names every column and JSON key the code writes, each as `name`:

  - log.csv's header and metrics.json's keys (top level and the design report) and
    scenario.json's top-level keys, from a 1 s hil-sim run of Example 2;
  - log.csv's optional columns (run_log.cpp), firmware.csv's header (step_recorder.hpp),
    both timing.csv headers and every firmware.json key (firmware_records.cpp), the plant's
    timing keys (plant_process.cpp), bus.json's keys (hilbench/hil_report.py), read from
    the source.

  outputs_doc_test.py --root SOURCE_DIR --hil-sim BUILD/bin/hil-sim
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile


def read(root, rel):
    with open(os.path.join(root, rel)) as f:
        return f.read()


def from_run(sim, root):
    """Columns and keys of a short hil-sim run."""
    with tempfile.TemporaryDirectory() as d:
        subprocess.run([sim, os.path.join(root, "scenarios/paper/example2_spsd.toml"),
                        "--duration", "1", "--out", d, "--quiet"], check=True,
                       stdout=subprocess.DEVNULL)
        with open(os.path.join(d, "log.csv")) as f:
            names = f.readline().strip().split(",")
        m = json.load(open(os.path.join(d, "metrics.json")))
        s = json.load(open(os.path.join(d, "scenario.json")))
    names += [k for k in m if not k.endswith("_reason")] + list(m["design"]) + list(s)
    return [("hil-sim run", n) for n in names]


def from_source(root):
    """(where, name) of every column and key the source writes."""
    out = []
    log = read(root, "hil_plant/run/run_log.cpp")
    out += [("run_log.cpp", n) for n in re.findall(r'h \+= ",(\w+)"', log)]
    step = re.search(r'kStepCsvHeader = "([^"]+)"',
                     read(root, "firmware/platform/linux/step_recorder.hpp")).group(1)
    out += [("step_recorder.hpp", n) for n in step.split(",")]
    fw = read(root, "firmware/platform/linux/firmware_records.cpp")
    for header in re.findall(r'"(period,[\w,]+)"', fw):
        out += [("timing.csv", n) for n in header.split(",")]
    out += [("firmware_records.cpp", n) for n in re.findall(r'\{"(\w+)",', fw)]
    out += [("firmware_records.cpp", n) for n in re.findall(r'j\["(\w+)"\]', fw)]
    plant = read(root, "hil_plant/process/plant_process.cpp")
    out += [("plant_process.cpp", n) for n in re.findall(r'(?:timing|e2e)\["(\w+)"\]', plant)]
    out += [("plant_process.cpp", n) for n in re.findall(r'\{"(\w+)", st\.', plant)]
    report = read(root, "tools/hilbench/hil_report.py")
    load = report[report.index("def bus_load"):report.index("def write_json_atomically")]
    out += [("hil_report.py bus_load", n) for n in re.findall(r'"(\w+)": ', load)]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", required=True)
    ap.add_argument("--hil-sim", required=True)
    a = ap.parse_args()
    doc = read(a.root, "docs/outputs.md")
    names = from_run(a.hil_sim, a.root) + from_source(a.root)
    # theta_hat2..3 are named as a range "theta_hat1 … theta_hat4".
    missing = sorted({(w, n) for w, n in names if f"`{n}`" not in doc and
                      not re.fullmatch(r"theta_hat[23]", n)})
    checked = len({n for _, n in names})
    if len(names) < 150:
        print(f"FAIL only {len(names)} names found in the code: the patterns no longer match")
        return 1
    for where, n in missing:
        print(f"FAIL docs/outputs.md does not name `{n}` ({where})")
    print(f"{checked} columns and keys checked, {len(missing)} missing from docs/outputs.md")
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
