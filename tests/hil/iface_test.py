#!/usr/bin/python3
"""Lockstep off vcan0 (CTest label `vcan`): `tools/run-hil SCENARIO --lockstep --iface vcan1`
inside the vcan session of tools/internal/ctest-vcan (vcan0 up; run-hil's tools/vcan brings
up vcan1 in the same kernel) writes a log.csv byte-identical to hil-sim's for the same
scenario and duration, its bus record holds frames on vcan1 only, and a candump on vcan0
for the whole run records nothing.

  iface_test.py --bin BIN_DIR --root SOURCE_DIR SCENARIO DURATION_S

Exit: 0 pass, 1 fail (the message says what).
"""
import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from support import check, fail, parser  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
from hilbench.codec import parse_candump_line  # noqa: E402

IFACE = "vcan1"


def same_bytes(a, b):
    with open(a, "rb") as fa, open(b, "rb") as fb:
        return fa.read() == fb.read()


def record_interfaces(path):
    """{interface: frames} of a candump -L file."""
    seen = {}
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            parsed = parse_candump_line(line)
            if parsed:
                seen[parsed[1]] = seen.get(parsed[1], 0) + 1
    return seen


def run_off_vcan0(a, out):
    """run-hil on IFACE with a candump on vcan0 around it: (run-hil's exit, vcan0 record)."""
    vcan0_log = os.path.join(out, "vcan0_candump.log")
    with open(vcan0_log, "w") as f:
        cap = subprocess.Popen(["candump", "-L", "vcan0"], stdout=f, stderr=subprocess.DEVNULL)
    time.sleep(0.3)
    cmd = [os.path.join(a.root, "tools", "run-hil"), a.scenario, "--lockstep", "--iface", IFACE,
           "--duration", str(a.duration), "--out", os.path.join(out, "hil"), "--no-plot",
           "--quiet"]
    r = subprocess.run(cmd, env=dict(os.environ, HIL_BIN=a.bin), timeout=1200)
    time.sleep(0.5)
    cap.send_signal(signal.SIGINT)
    cap.wait(timeout=30)
    return r.returncode, vcan0_log


def main():
    p = parser(__doc__.split("\n")[0], bin_dir=True)
    p.add_argument("scenario")
    p.add_argument("duration", type=float)
    a = p.parse_args()
    if subprocess.run(["ip", "link", "show", "vcan0"], capture_output=True).returncode != 0:
        fail("no vcan0 here: run through tools/internal/ctest-vcan (label vcan)")
    with tempfile.TemporaryDirectory(prefix="iface_test.") as out:
        rc, vcan0_log = run_off_vcan0(a, out)
        check(rc == 0, f"tools/run-hil --lockstep --iface {IFACE} exits 0 (got {rc})")
        hil = os.path.join(out, "hil")
        sim = os.path.join(out, "sim")
        r = subprocess.run([os.path.join(a.bin, "hil-sim"), a.scenario, "--duration",
                            str(a.duration), "--out", sim, "--quiet"], capture_output=True)
        check(r.returncode == 0, f"hil-sim of the same scenario exits 0 (got {r.returncode})")
        check(same_bytes(os.path.join(hil, "log.csv"), os.path.join(sim, "log.csv")),
              f"log.csv over {IFACE} is byte-identical to hil-sim's ({a.duration:g} s)")
        seen = record_interfaces(os.path.join(hil, "candump.log"))
        # At least one frame per ms (a State and a Command per period at 1 kHz: two).
        check(set(seen) == {IFACE} and seen[IFACE] >= 1000 * a.duration,
              f"the run's bus record holds its frames, on {IFACE} only ({seen})")
        vcan0 = record_interfaces(vcan0_log)
        check(os.path.getsize(vcan0_log) == 0 and not vcan0,
              f"nothing was sent on vcan0 during the run ({os.path.getsize(vcan0_log)} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
