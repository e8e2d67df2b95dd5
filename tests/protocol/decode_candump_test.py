#!/usr/bin/python3
"""tools/decode-candump against the C++ codec: decodes a candump -L log written
by make_candump_sample (frames from the C++ encoder, plus bad ones) and checks
every frame's message, status and signal values, bit for bit, and the counts.

    decode_candump_test.py MAKE_SAMPLE DECODE_CANDUMP DBC WORKDIR
"""
import csv
import json
import os
import subprocess
import sys


def main():
    make_sample, decoder, dbc, workdir = sys.argv[1:5]
    os.makedirs(workdir, exist_ok=True)
    log = os.path.join(workdir, "sample.log")
    expected_path = os.path.join(workdir, "expected.txt")
    out_csv = os.path.join(workdir, "decoded.csv")
    summary_json = os.path.join(workdir, "summary.json")
    split_dir = os.path.join(workdir, "split")
    subprocess.run([make_sample, log, expected_path], check=True)
    subprocess.run(["/usr/bin/python3", decoder, log, "--dbc", dbc, "-o", out_csv,
                    "--split-dir", split_dir, "--summary-json", summary_json], check=True)

    with open(expected_path) as f:
        expected = [line.rstrip("\n").split(",", 2) for line in f if line.strip()]
    with open(out_csv) as f:
        rows = list(csv.DictReader(f))
    failures = []
    if len(rows) != len(expected):
        failures.append(f"{len(rows)} decoded rows, {len(expected)} expected")
    for i, (row, (message, status, signals)) in enumerate(zip(rows, expected)):
        where = f"frame {i} ({row['can_id']})"
        if row["message"] != message:
            failures.append(f"{where}: message {row['message']!r}, expected {message!r}")
        if row["status"] != status:
            failures.append(f"{where}: status {row['status']!r}, expected {status!r}")
        for pair in filter(None, signals.split(";")):
            name, value = pair.split("=")
            got = row.get(name, "")
            if got == "" or float(got) != float(value):  # exact: same double as C++
                failures.append(f"{where}: {name} = {got!r}, C++ decoded {value}")

    with open(summary_json) as f:
        summary = json.load(f)
    statuses = [s for _, s, _ in expected]
    invalid = sum(s in ("bad_crc", "bad_length", "unknown_id", "out_of_range",
                        "wrong_sequence") for s in statuses)
    if summary["invalid"] != invalid:
        failures.append(f"summary invalid {summary['invalid']}, expected {invalid}")
    if summary["per_message"].get("State") != sum(m == "State" for m, _, _ in expected):
        failures.append(f"summary State count {summary['per_message'].get('State')}")
    if summary["per_status"].get("repeated") != 1:
        failures.append(f"summary repeated {summary['per_status'].get('repeated')}")
    with open(os.path.join(split_dir, "Command.csv")) as f:
        commands = list(csv.DictReader(f))
    if len(commands) != sum(m == "Command" for m, _, _ in expected):
        failures.append(f"split Command.csv has {len(commands)} rows")

    for failure in failures:
        print("FAIL:", failure)
    print(f"decode-candump: {len(rows)} frames checked, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
