#!/usr/bin/python3
"""hil-replay's command line on records made without a bus (make_replay_log: the firmware's
task and the lockstep plant over the in-memory bus, logged as candump -L):

  - a record replays bit-identical: exit 0, the summary line counts every Command;
  - a run directory (hil-sim --out DIR: its scenario.json, with the record beside it) needs
    no --scenario;
  - a record whose firmware ran other gains: exit 1, the first differing period named
    (checked against the two records' Commands, compared here independently), both
    payloads printed;
  - bad input, exit 2 with the reason: a malformed line (FILE:LINE), a record missing a
    Command (FILE:LINE of the counter jump), an unreadable log,
    no State frame of the node (--node), a log file without --scenario, a scenario error
    (file, key), an unknown flag.

  replay_cli_test.py --bin BUILD/bin --maker make_replay_log --root SOURCE_DIR
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "hil"))
import support  # noqa: E402
from support import check  # noqa: E402


def replay(a, *args):
    r = subprocess.run([os.path.join(a.bin, "hil-replay"), *args], capture_output=True,
                       text=True, timeout=120)
    return r.returncode, r.stdout, r.stderr


def commands(path):
    """The data of every Command frame (id 0x02N) of a candump -L log, in order."""
    out = []
    with open(path) as f:
        for line in f:
            frame = line.split()[2]
            if re.match(r"^02[0-9A-F]#", frame):
                out.append(frame)
    return out


def main():
    p = support.parser(__doc__, bin_dir=True)
    p.add_argument("--maker", required=True)
    a = p.parse_args()
    work = tempfile.mkdtemp(prefix="hil-replay-test-")
    scenario = os.path.join(a.root, "scenarios", "paper", "example2_spsd.toml")
    log = os.path.join(work, "candump.log")
    subprocess.run([a.maker, scenario, log, "3", "double", "noise"], check=True)

    rc, out, err = replay(a, log, "--scenario", scenario)
    last = out.strip().splitlines()[-1] if out.strip() else ""
    check(rc == 0, f"identical record: exit 0 (got {rc}; {err.strip()})")
    check(last == "3000 Commands replayed, 3000 identical, first difference: none",
          f"summary line: {last!r}")
    check("30 invalid" in out and "State frame not used: bad_crc" in out,
          "the noise's bad-CRC States are reported and not used")

    # A run directory: hil-sim's scenario.json beside the record.
    run = os.path.join(work, "run")
    subprocess.run([os.path.join(a.bin, "hil-sim"), scenario, "--out", run, "--duration", "1",
                    "--quiet"], check=True, stdout=subprocess.DEVNULL)
    shutil.copy(log, os.path.join(run, "candump.log"))
    rc, out, err = replay(a, run)
    check(rc == 0 and out.strip().endswith("3000 identical, first difference: none"),
          f"run directory (scenario.json): exit 0 (got {rc}; {err.strip()})")

    # Other gains: the first period whose Commands differ, by an independent comparison.
    other = os.path.join(work, "other_gains.toml")
    with open(scenario) as f:
        text = f.read()
    with open(other, "w") as f:
        f.write(text.replace("k_a = [6.5, 10.0, 8.0, 5.0]", "k_a = [6.5, 10.0, 8.0, 5.5]"))
    other_log = os.path.join(work, "other.log")
    subprocess.run([a.maker, other, other_log, "3"], check=True)
    x, y = commands(log), commands(other_log)
    first = next(i for i, (u, v) in enumerate(zip(x, y)) if u != v)
    rc, out, err = replay(a, other_log, "--scenario", scenario)
    check(rc == 1, f"other gains: exit 1 (got {rc})")
    check(out.strip().endswith(f"first difference: period {first}"),
          f"other gains: the summary names period {first}: {out.strip().splitlines()[-1]!r}")
    check(f"recorded: {y[first]}" in out and f"replayed: {x[first]}" in out,
          "both payloads of the first difference printed")

    # Bad input: exit 2, nothing replayed.
    with open(log) as f:
        lines = f.readlines()
    bad = os.path.join(work, "bad.log")
    with open(bad, "w") as f:
        f.writelines(lines[:41] + ["(1700000000.000100) vcan0 010#0G\n"] + lines[41:])
    rc, out, err = replay(a, bad, "--scenario", scenario)
    check(rc == 2 and f"{bad}:42:" in err and "not hexadecimal" in err,
          f"malformed line: exit 2 naming {os.path.basename(bad)}:42 ({err.strip()})")
    gap = os.path.join(work, "gap.log")
    command_lines = [i for i, x in enumerate(lines) if x.split()[2].startswith("020#")]
    drop = command_lines[700]
    with open(gap, "w") as f:
        f.writelines(lines[:drop] + lines[drop + 1:])
    rc, out, err = replay(a, gap, "--scenario", scenario)
    check(rc == 2 and f"{gap}:{command_lines[701]}: the record misses Commands" in err,
          f"a Command missing from the record: exit 2 naming the line ({err.strip()})")
    rc, _, err = replay(a, os.path.join(work, "missing.log"), "--scenario", scenario)
    check(rc == 2 and "missing.log" in err, f"unreadable log: exit 2 ({err.strip()})")
    rc, _, err = replay(a, log, "--scenario", scenario, "--node", "5")
    check(rc == 2 and "no valid State frame of node 5" in err,
          f"no State of the node: exit 2 ({err.strip()})")
    empty = os.path.join(work, "empty.log")
    open(empty, "w").close()
    rc, _, err = replay(a, empty, "--scenario", scenario)
    check(rc == 2 and "no valid State frame" in err, f"empty log: exit 2 ({err.strip()})")
    rc, _, err = replay(a, log)
    check(rc == 2 and "--scenario" in err, f"log without --scenario: exit 2 ({err.strip()})")
    broken = os.path.join(work, "broken.toml")
    with open(broken, "w") as f:
        f.write(text.replace("k1 = 15.0", "k1 = -15.0"))
    rc, _, err = replay(a, log, "--scenario", broken)
    check(rc == 2 and "broken.toml" in err and "k1" in err,
          f"scenario error: exit 2, file and key ({err.strip()})")
    rc, _, err = replay(a, log, "--scenario", scenario, "--no-such-flag")
    check(rc == 2 and "usage: hil-replay" in err, "unknown flag: exit 2 with the usage")
    rc, out, _ = replay(a, "--help")
    check(rc == 0 and "Exit codes: 0" in out, "--help: exit 0 with the exit codes")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
