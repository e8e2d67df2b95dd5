#!/usr/bin/python3
"""tools/demo end to end, short (label vcan): the default demo with --duration S ends 0,
prints the SP-SD vs Z00 table and writes the comparison PNG; a real-time request above what
this environment holds is refused with its reason and exit 2.

  demo_test.py --root SOURCE_DIR [--duration S]
"""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from support import check, parser  # noqa: E402

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def main():
    ap = parser()
    ap.add_argument("--duration", default="8")
    a = ap.parse_args()
    demo = os.path.join(a.root, "tools", "demo")

    refused = subprocess.run([demo, "--realtime", "--rate", "10000", "--no-build"],
                             capture_output=True, text=True, timeout=120)
    check(refused.returncode == 2, f"10 kHz in real time refused with exit 2 "
          f"(got {refused.returncode}): {refused.stderr.strip()[:200]}")
    check("refusing" in refused.stderr and "Hz" in refused.stderr, "the refusal gives its reason")

    with tempfile.TemporaryDirectory(prefix="hil-demo-") as out:
        r = subprocess.run([demo, "--duration", a.duration, "--no-build", "--out", out],
                           capture_output=True, text=True, timeout=1200)
        sys.stdout.write(r.stdout[-3000:])
        sys.stderr.write(r.stderr[-2000:])
        check(r.returncode == 0, f"tools/demo --duration {a.duration} exits 0 (got {r.returncode})")
        for row in ("SP-SD (lockstep)", "Z00 (lockstep)", "SP-SD (real time)"):
            check(row in r.stdout, f"table row {row!r} printed")
        check("log.csv = hil-sim's" in r.stdout, "lockstep runs bit-identical to hil-sim")
        table = os.path.join(out, "demo_table.txt")
        check(os.path.isfile(table), "demo_table.txt written")
        png = os.path.join(out, "demo_compare.png")
        with open(png, "rb") as f:
            check(f.read(8) == PNG_SIGNATURE, "demo_compare.png is a PNG")
        for run in ("spsd-lockstep", "z00-lockstep", "spsd-realtime"):
            check(os.path.isfile(os.path.join(out, run, "error.png")), f"{run}: figures written")


if __name__ == "__main__":
    main()
