#!/usr/bin/python3
"""Instructions per control step and per task period of the SIL images of one
mcu build tree, float and fixed, measured in the same run (QEMU -icount
shift=0: TIM2 counts executed instructions, firmware/platform/stm32/
instruction_counter.hpp; the images print "cost control_step ..." and
"cost task_period ..." lines).

  instruction_costs.py --root DIR --build BUILD_DIR [--duration S]
                       [--fixed-below-float] [--max FIGURE=N ...]

Runs hil-mcu-sil-float and hil-mcu-sil-fixed of BUILD_DIR with
"duration=S rows=0" (default 0.5 s of Example 1: 5000 periods) and prints
one line per image and figure (min / mean / max). Checks:
  --fixed-below-float   the fixed image's mean is below the float image's, for
                        the control step and for the whole task period (the
                        FPU-less M3: soft-float against Q16);
  --max FIGURE=N        a budget on a mean, FIGURE = SCALAR.control_step or
                        SCALAR.task_period (e.g. float.control_step=1600).
Exit 1 when an image fails or a check does not hold.
"""
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "hil"))
import support  # noqa: E402

COST = re.compile(r"^cost (\w+) scalar=\S+ instructions min=(\d+) mean=(\d+) max=(\d+) steps=(\d+)$")


def measure(root, image, duration):
    r = subprocess.run([os.path.join(root, "tools/run-qemu"), "--icount", "--timeout", "600", image,
                        f"duration={duration}", "rows=0"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    costs = {}
    for line in r.stdout.splitlines():
        m = COST.match(line.strip())
        if m:
            costs[m.group(1)] = {"min": int(m.group(2)), "mean": int(m.group(3)),
                                 "max": int(m.group(4)), "steps": int(m.group(5))}
    return r.returncode, costs, r.stdout


def main():
    ap = support.parser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--duration", type=float, default=0.5)
    ap.add_argument("--fixed-below-float", action="store_true")
    ap.add_argument("--max", action="append", default=[], metavar="FIGURE=N")
    a = ap.parse_args()
    images = os.path.join(a.build, "firmware/platform/stm32/images")
    tally = support.Tally()
    check = tally.check

    costs = {}
    for scalar in ("float", "fixed"):
        image = os.path.join(images, f"hil-mcu-sil-{scalar}.elf")
        if not os.path.isfile(image):
            check(False, f"{image} exists (build it: cmake --build {a.build})")
            continue
        status, c, output = measure(a.root, image, a.duration)
        ok = status == 0 and "control_step" in c and "task_period" in c
        check(ok, f"hil-mcu-sil-{scalar} ran and printed its costs (status {status})")
        if not ok:
            print(output[-2000:])
            continue
        costs[scalar] = c
        for figure in ("control_step", "task_period"):
            s = c[figure]
            print(f"figure instructions {scalar}.{figure} min={s['min']} mean={s['mean']} "
                  f"max={s['max']} steps={s['steps']} ({os.path.basename(a.build)})")
    if a.fixed_below_float and len(costs) == 2:
        for figure in ("control_step", "task_period"):
            fx, fl = costs["fixed"][figure]["mean"], costs["float"][figure]["mean"]
            check(fx < fl, f"{figure}: fixed {fx} < float {fl} instructions (mean; "
                           f"fixed/float = {fx / fl:.2f})")
    for spec in a.max:
        name, _, limit = spec.partition("=")
        scalar, _, figure = name.partition(".")
        value = costs.get(scalar, {}).get(figure, {}).get("mean")
        check(value is not None and value <= int(limit),
              f"{name} mean {value} <= {limit} instructions")
    failures = len(tally.failures)
    print(f"{'FAILED' if failures else 'passed'}: {failures} check(s) failed")
    return tally.exit_status()


if __name__ == "__main__":
    sys.exit(main())
