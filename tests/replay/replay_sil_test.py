#!/usr/bin/python3
"""hil-replay --sil: the record's lockstep batches replayed by the STM32 replay image
(hil-mcu-replay-float / -fixed of the mcu tree, example2_spsd compiled in) under QEMU.

  - a 10 s record of each scalar (made without a bus by make_replay_log, with frames to skip
    and bad CRCs mixed in): 10,000 Commands identical on the image, as on the host;
  - a double record replayed in float: the image and the host name the same first
    differing period, and exit 1;
  - an image of another scalar than --scalar: exit 2, nothing compared.

  replay_sil_test.py --bin BUILD/bin --maker make_replay_log --images MCU/images --root SRC
"""
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "hil"))
import support  # noqa: E402
from support import check, fail  # noqa: E402


def main():
    p = support.parser(__doc__, bin_dir=True)
    p.add_argument("--maker", required=True)
    p.add_argument("--images", required=True)
    a = p.parse_args()
    scenario = os.path.join(a.root, "scenarios", "paper", "example2_spsd.toml")
    image = {s: os.path.join(a.images, f"hil-mcu-replay-{s}.elf") for s in ("float", "fixed")}
    for path in image.values():
        if not os.path.isfile(path):
            fail(f"{path} missing: build the mcu tree (cmake --preset mcu && cmake --build "
                 "build/mcu)")
    work = tempfile.mkdtemp(prefix="hil-replay-sil-")

    def replay(log, scalar, sil):
        r = subprocess.run([os.path.join(a.bin, "hil-replay"), log, "--scenario", scenario,
                            "--scalar", scalar, "--sil", sil], capture_output=True, text=True,
                           timeout=600)
        lines = r.stdout.strip().splitlines()
        return r.returncode, lines, r.stderr

    for scalar in ("float", "fixed"):
        log = os.path.join(work, f"{scalar}.log")
        subprocess.run([a.maker, scenario, log, "10", scalar, "noise"], check=True)
        rc, lines, err = replay(log, scalar, image[scalar])
        check(rc == 0 and lines[-1] == "SIL: 10000 Commands replayed, 10000 identical, first "
              "difference: none" and "10000 Commands replayed, 10000 identical, first "
              "difference: none" in lines,
              f"{scalar}: 10,000 Commands identical on the image and the host "
              f"(exit {rc}; {lines[-1] if lines else err.strip()})")

    log = os.path.join(work, "double.log")
    subprocess.run([a.maker, scenario, log, "10", "double"], check=True)
    rc, lines, err = replay(log, "float", image["float"])
    host = [x for x in lines if x.endswith(" identical, first difference: period " +
                                           x.rsplit(" ", 1)[-1]) and not x.startswith("SIL")]
    sil = lines[-1] if lines else ""
    check(rc == 1 and host and sil.startswith("SIL: ") and
          sil.rsplit(" ", 1)[-1] == host[0].rsplit(" ", 1)[-1] and
          not sil.endswith("difference: none"),
          f"double record in float: the image and the host name the same period "
          f"({host[0] if host else '?'} / {sil}; exit {rc})")

    rc, lines, err = replay(os.path.join(work, "float.log"), "float", image["fixed"])
    check(rc == 2 and "fixed-q16" in err, f"image of another scalar: exit 2 ({err.strip()})")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
