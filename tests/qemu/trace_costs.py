#!/usr/bin/python3
"""Where a SIL image's instructions go: an execution trace under QEMU,
attributed to functions (docs/mcu.md, "Fewer instructions per step").

  trace_costs.py IMAGE [--duration S] [--top N]

Runs IMAGE (a hil-mcu-sil-* image) for S seconds of its scenario (default
0.003: 30 periods at 10 kHz) with -icount shift=0, -singlestep and
-d exec,nochain, so that the log has one line per executed instruction. The
two measured windows of SilRun::Period, the task period (Poll +
ServiceLockstep) and the control step (ControlLaw::Compute), are found from
the image's own calls of InstructionCounter::Now() (objdump); every
instruction inside a window is attributed to the function holding its
address (arm-none-eabi-nm). Prints, per window, the mean instructions per
period and the functions that spend them. A tool, not a test.
"""
import argparse
import bisect
import collections
import os
import re
import subprocess
import sys
import tempfile


def symbols(image):
    out = subprocess.run(["arm-none-eabi-nm", "-C", "-S", "-n", image], capture_output=True,
                         text=True, check=True).stdout
    table = []
    for line in out.splitlines():
        parts = line.split(" ", 3)
        if len(parts) == 4 and parts[2] in "tTwW":
            table.append((int(parts[0], 16) & ~1, int(parts[1], 16), parts[3]))
    table.sort()
    return table


def windows(image, table):
    """[(start_pc, end_pc)]: after each odd counter read up to the next one."""
    period = next((s for s in table if "SilRun::Period" in s[2]), None)
    if period is None:
        sys.exit(f"trace_costs: no SilRun::Period in {image} (a hil-mcu-sil-* image?)")
    dis = subprocess.run(["arm-none-eabi-objdump", "-d", "-C", "--no-show-raw-insn", image,
                          f"--start-address={period[0]}",
                          f"--stop-address={period[0] + period[1]}"],
                         capture_output=True, text=True, check=True).stdout
    calls = [int(m.group(1), 16) for m in re.finditer(
        r"^\s*([0-9a-f]+):\s+bl\s+[0-9a-f]+ <hil::stm32f4::InstructionCounter::Now\(\)>", dis, re.M)]
    if len(calls) < 4:
        sys.exit(f"trace_costs: expected 4 counter reads in SilRun::Period, found {len(calls)}")
    return [("task_period", calls[0] + 4, calls[1]), ("control_step", calls[2] + 4, calls[3])]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("image")
    ap.add_argument("--duration", type=float, default=0.003)
    ap.add_argument("--top", type=int, default=30)
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
    machine = subprocess.run([os.path.join(root, "tools/internal/qemu-machine"), a.image],
                             capture_output=True, text=True, check=True).stdout.strip()
    table = symbols(a.image)
    starts = [s[0] for s in table]
    spans = windows(a.image, table)
    with tempfile.TemporaryDirectory() as tmp:
        log = os.path.join(tmp, "trace.log")
        run = subprocess.run(
            ["qemu-system-arm", "-M", machine, "-nographic", "-monitor", "none", "-serial", "null",
             "-semihosting-config",
             f"enable=on,target=native,arg=x,arg=duration={a.duration},arg=rows=0",
             "-icount", "shift=0,align=off,sleep=off", "-singlestep", "-d", "exec,nochain",
             "-D", log, "-kernel", a.image],
            stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=600)
        for line in run.stdout.splitlines():
            if line.startswith("cost "):
                print(line)
        pc_of = re.compile(r"Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/")
        pcs = []
        with open(log) as f:
            for line in f:
                m = pc_of.match(line)
                if m:
                    pcs.append(int(m.group(1), 16))
    for name, start, end in spans:
        inside, entries, spent = False, 0, collections.Counter()
        for pc in pcs:
            if pc == start:
                inside, entries = True, entries + 1
            elif pc == end and inside:
                inside = False
            elif inside:
                i = bisect.bisect_right(starts, pc) - 1
                spent[table[i][2] if i >= 0 else "?"] += 1
        if not entries:
            print(f"{name}: window {start:#x}..{end:#x} never entered")
            continue
        print(f"{name}: {sum(spent.values()) / entries:.1f} instructions per period "
              f"({entries} periods traced)")
        for function, n in spent.most_common(a.top):
            print(f"  {n / entries:8.1f}  {function[:120]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
