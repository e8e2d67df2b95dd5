"""tools/size-report's figures as JSON (tools/internal/size-report-json).

Reads on stdin the lines tools/size-report collects, one per image and one per cost figure:
  image NAME FLASH_B STATIC_RAM_B STACK_USED_B|-|? STACK_REGION_B
  NAME cost FIGURE scalar=S instructions min=N mean=N max=N steps=N
and writes FILE: {"build_dir", "flash_budget_B", "ram_budget_B", "image_args", "status",
"images": {NAME: {"flash_B", "static_ram_B", "stack_used_B" (null: not run or not printed),
"stack_region_B", "instructions": {FIGURE: {"scalar", "min", "mean", "max", "steps"}}}}}.
Instructions are counted under QEMU -icount shift=0 (one per executed instruction).
"""
import argparse
import json
import os
import re
import sys

COST = re.compile(r"^(\S+) cost (\w+) scalar=(\S+) instructions min=(\d+) mean=(\d+) max=(\d+) "
                  r"steps=(\d+)$")


def parse(lines):
    """{NAME: figures} from size-report's record lines; raises ValueError on a bad line."""
    images = {}
    for line in lines:
        line = line.strip()
        if not line:
            continue
        parts = line.split()
        if parts[0] == "image" and len(parts) == 6:
            name, flash, ram, used, region = parts[1:]
            images[name] = {"flash_B": int(flash), "static_ram_B": int(ram),
                            "stack_used_B": int(used) if used.isdigit() else None,
                            "stack_region_B": int(region), "instructions": {}}
            continue
        m = COST.match(line)
        if not m or m.group(1) not in images:
            raise ValueError(f"unexpected line {line!r}")
        name, figure, scalar, lo, mean, hi, steps = m.groups()
        images[name]["instructions"][figure] = {"scalar": scalar, "min": int(lo),
                                                "mean": int(mean), "max": int(hi),
                                                "steps": int(steps)}
    return images


def main(argv=None):
    ap = argparse.ArgumentParser(prog="size-report-json", description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--flash-budget", type=int, required=True)
    ap.add_argument("--ram-budget", type=int, required=True)
    ap.add_argument("--image-args", default="")
    ap.add_argument("--status", type=int, required=True)
    a = ap.parse_args(argv)
    try:
        images = parse(sys.stdin)
    except ValueError as e:
        print(f"size-report-json: {e}", file=sys.stderr)
        return 2
    doc = {"build_dir": a.build, "flash_budget_B": a.flash_budget, "ram_budget_B": a.ram_budget,
           "image_args": a.image_args or None, "status": a.status, "images": images}
    try:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        with open(a.out + ".part", "w") as f:
            json.dump(doc, f, indent=1)
        os.replace(a.out + ".part", a.out)
    except OSError as e:
        print(f"size-report-json: {a.out}: {e}", file=sys.stderr)
        return 1
    return 0
