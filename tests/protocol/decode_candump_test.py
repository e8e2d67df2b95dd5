#!/usr/bin/python3
"""The Python codec (tools/hilbench/codec.py) and the tools on it against the C++ codec:

1. tools/decode-candump decodes a candump -L log written by make_candump_sample
   (frames from the C++ encoder, plus bad ones): every frame's message, status and
   signal values, bit for bit, and the counts;
2. hilbench.codec.encode builds, from the values the C++ encoder was given (ties,
   saturation, NaN included), the same frame and status, for every message;
3. the C++ decoder accepts what tools/fault-frame emits (override and --clear), with
   the mode, delta, node and counter asked for, and agrees with the Python decoder.

    decode_candump_test.py MAKE_SAMPLE DECODE_CANDUMP DBC WORKDIR FAULT_FRAME
"""
import csv
import json
import math
import os
import subprocess
import sys


def parse_signals(text):
    """{name: float} of "A=1;B=2.5"."""
    return {k: float(v) for k, v in (pair.split("=") for pair in filter(None, text.split(";")))}


def check_encoder(codec, dbc, cases_path, failures):
    """Python encode of every CASES line gives the C++ frame and status."""
    n = 0
    with open(cases_path) as f:
        for line in f:
            message, node, status, frame, signals = line.rstrip("\n").split(",", 4)
            values = parse_signals(signals)
            counter = int(values.pop("Counter"))
            msg = dbc.message(message)
            values = {k: (v if not msg.signal(k).is_integer() else int(v))
                      for k, v in values.items()}
            can_id, data, got_status = codec.encode(msg, values, int(node), counter)
            got = codec.cansend_text(can_id, data)
            n += 1
            if (got, got_status) != (frame, status):
                failures.append(f"encode {message} {signals} node {node}: Python {got} "
                                f"{got_status}, C++ {frame} {status}")
    return n


def same_double(a, b):
    return a == b or (math.isnan(a) and math.isnan(b))


def check_fault_frame(codec, dbc, fault_frame, make_sample, workdir, failures):
    """What tools/fault-frame emits decodes in C++ (and the same in Python)."""
    # Without --counter each call takes the next counter after the last one printed (0 when
    # the counter file is new, 15 wraps to 0); --counter C is used and recorded.
    cases = [(["0.5"], 1, 0.5, 0, 0), (["1e-4"], 1, 1e-4, 0, 1), (["1"], 1, 1.0, 0, 2),
             (["0.33333", "--counter", "3"], 1, 0.3333, 0, 3),
             (["0.75", "--node", "15", "--counter", "15"], 1, 0.75, 15, 15),
             (["--clear"], 0, 1.0, 0, 0), (["--clear", "--node", "5", "--counter", "9"], 0, 1.0, 5, 9),
             (["--loss", "0.1"], 2, 1.0, 0, 10), (["--loss", "0", "--counter", "4"], 2, 1.0, 0, 4),
             (["--loss", "1", "--node", "3", "--counter", "7"], 2, 1.0, 3, 7)]
    env = dict(os.environ, HIL_FAULT_COUNTER_FILE=os.path.join(workdir, "fault_frame.counter"))
    if os.path.exists(env["HIL_FAULT_COUNTER_FILE"]):
        os.remove(env["HIL_FAULT_COUNTER_FILE"])
    frames = [subprocess.run([fault_frame, *args], check=True, capture_output=True, env=env,
                             text=True).stdout.strip() for args, *_ in cases]
    lines = subprocess.run([make_sample, "--decode", *frames], check=True, capture_output=True,
                           text=True).stdout.splitlines()
    for (args, mode, delta, node, counter), frame, line in zip(cases, frames, lines):
        where = f"fault-frame {' '.join(args)} -> {frame}"
        message, status, signals = line.split(",", 2)
        if (message, status) != ("FaultInject", "ok"):
            failures.append(f"{where}: C++ decodes {message} {status}")
            continue
        cpp = parse_signals(signals)
        if (cpp["Mode"], cpp["Delta"], cpp["Counter"]) != (mode, delta, counter):
            failures.append(f"{where}: C++ decodes {signals}")
        can_id, data = codec.parse_cansend_text(frame)
        if can_id & codec.NODE_MASK != node:
            failures.append(f"{where}: node {can_id & codec.NODE_MASK}, asked {node}")
        _, py_status, py_values = codec.decode(dbc, can_id, data)
        if py_status != "ok" or {k: float(v) for k, v in py_values.items()} != cpp:
            failures.append(f"{where}: Python decodes {py_status} {py_values}, C++ {cpp}")
    if len(lines) != len(cases):
        failures.append(f"make_candump_sample --decode gave {len(lines)} lines for "
                        f"{len(cases)} frames")
    return len(cases)


def main():
    make_sample, decoder, dbc_path, workdir, fault_frame = sys.argv[1:6]
    sys.path.insert(0, os.path.dirname(os.path.realpath(decoder)))
    from hilbench import codec
    dbc = codec.Dbc(dbc_path)
    os.makedirs(workdir, exist_ok=True)
    log = os.path.join(workdir, "sample.log")
    expected_path = os.path.join(workdir, "expected.txt")
    cases_path = os.path.join(workdir, "encoder_cases.txt")
    out_csv = os.path.join(workdir, "decoded.csv")
    summary_json = os.path.join(workdir, "summary.json")
    split_dir = os.path.join(workdir, "split")
    subprocess.run([make_sample, log, expected_path, cases_path], check=True)
    subprocess.run([decoder, log, "--dbc", dbc_path, "-o", out_csv,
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
            # exact: the same double as C++ (NaN: a NotAvailable reading, on both sides)
            if got == "" or not same_double(float(got), float(value)):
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

    encoded = check_encoder(codec, dbc, cases_path, failures)
    faults = check_fault_frame(codec, dbc, fault_frame, make_sample, workdir, failures)

    for failure in failures[:50]:
        print("FAIL:", failure)
    print(f"decode-candump: {len(rows)} frames checked; encoder: {encoded} frames; "
          f"fault-frame: {faults} frames; {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
