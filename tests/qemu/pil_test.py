#!/usr/bin/python3
"""Processor in the loop, lockstep: tools/run-pil (the hil-mcu-pil-SCALAR image
under QEMU, SLCAN over its USART, slcanpty and hil-plant on vcan0 inside
User-Mode Linux) against hil-sim on the host.

  pil_test.py --root DIR --scalar fixed|float --duration S [--inject-faults]
              [--tolerance-rad TOL] [--target m4f|m3]

Checks: run-pil exits 0; the plant's log.csv equals hil-sim's byte for byte in
every column the plant records (t, x, x_d, error, velocities, u, tau, delta;
theta_hat is the firmware's and the plant logs it as nan); with
--inject-faults, every malformed SLCAN line and bad-CRC State injected on the
serial side is counted by the firmware and none is applied (the log is still
hil-sim's). --tolerance-rad: instead of bit identity, max |x_pil - x_sim| ≤ TOL
(float: the host's Eigen sums 4-vectors in SSE packets, the M4F in order, so
the last bit of u can differ; docs/mcu.md). Prints the PIL lockstep throughput (periods per second of wall
time, from candump's time stamps of the first and last State).
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

failures = 0


def check(ok, what):
    global failures
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures += 1


def plant_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    keep = [i for i, name in enumerate(rows[0]) if not name.startswith("theta_hat")]
    return [[row[i] for i in keep] for row in rows]


def state_times(candump):
    times = []
    with open(candump) as f:
        for line in f:
            parts = line.split()
            if len(parts) == 3 and parts[2].split("#")[0][:2] == "01":
                times.append(float(parts[0].strip("()")))
    return times


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", required=True)
    ap.add_argument("--scalar", choices=("fixed", "float"), required=True)
    ap.add_argument("--duration", type=float, required=True)
    ap.add_argument("--scenario", default="scenarios/paper/example2_spsd.toml")
    ap.add_argument("--inject-faults", action="store_true")
    ap.add_argument("--tolerance-rad", type=float)
    ap.add_argument("--target", choices=("m4f", "m3"), default="m4f",
                    help="m3: the STM32F205 (Cortex-M3, no FPU) image of the mcu-m3 tree")
    a = ap.parse_args()
    scenario = os.path.join(a.root, a.scenario)
    with tempfile.TemporaryDirectory() as tmp:
        sim, pil = os.path.join(tmp, "sim"), os.path.join(tmp, "pil")
        subprocess.run([os.path.join(a.root, "build/host/bin/hil-sim"), scenario, "--out", sim,
                        "--duration", str(a.duration), "--scalar", a.scalar, "--quiet"],
                       check=True, stdout=subprocess.DEVNULL)
        cmd = [os.path.join(a.root, "tools/run-pil"), scenario, "--lockstep", "--scalar",
               a.scalar, "--duration", str(a.duration), "--out", pil, "--no-plot", "--quiet",
               "--target", a.target]
        if a.inject_faults:
            cmd.append("--inject-faults")
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        check(r.returncode == 0, f"run-pil exits 0 (got {r.returncode})")
        if r.returncode != 0:
            print(r.stdout[-4000:])
            return 1
        sim_rows, pil_rows = plant_columns(os.path.join(sim, "log.csv")), \
            plant_columns(os.path.join(pil, "log.csv"))
        if sim_rows != pil_rows:
            for i, (x, y) in enumerate(zip(sim_rows, pil_rows)):
                if x != y:
                    print(f"first difference at row {i}:\n  sim: {x}\n  pil: {y}")
                    break
        if a.tolerance_rad is None:
            check(len(sim_rows) > 1 and sim_rows == pil_rows,
                  f"PIL {a.target} {a.scalar} log.csv bit-identical to hil-sim --scalar {a.scalar} "
                  f"({len(sim_rows) - 1} rows, plant columns)")
        else:
            x = sim_rows[0].index("x_rad")
            worst = max((abs(float(p[x]) - float(q[x])) for p, q in zip(sim_rows[1:], pil_rows[1:])),
                        default=float("inf"))
            check(len(sim_rows) == len(pil_rows) > 1 and worst <= a.tolerance_rad,
                  f"PIL {a.scalar}: max |x - x_sim| = {worst:.3g} rad <= {a.tolerance_rad:g} rad "
                  f"over {len(sim_rows) - 1} rows ({'bit-identical' if sim_rows == pil_rows else 'not bit-identical'})")
        with open(os.path.join(pil, "firmware.json")) as f:
            fw = json.load(f)
        check(fw.get("steps") == len(sim_rows) - 1,
              f"the image stepped once per period ({fw.get('steps')} steps)")
        if a.inject_faults:
            with open(os.path.join(pil, "injected.json")) as f:
                inj = json.load(f)
            check(inj["rounds"] > 0, f"faults injected ({inj})")
            # The line may carry one partial line from before slcanpty opened it,
            # and the last round may land after the image ended (RunControl stop
            # reaches it before the injector is stopped): that round is unread.
            check(inj["malformed_lines"] - 4 <= fw["slcan_malformed_lines"]
                  <= inj["malformed_lines"] + 2,
                  f"malformed SLCAN lines counted: {fw['slcan_malformed_lines']} for "
                  f"{inj['malformed_lines']} injected")
            check(inj["bad_crc_states"] - 1 <= fw["state_bad_crc"] <= inj["bad_crc_states"],
                  f"bad-CRC States counted: {fw['state_bad_crc']} for "
                  f"{inj['bad_crc_states']} injected")
        times = state_times(os.path.join(pil, "candump.log"))
        if len(times) > 1 and times[-1] > times[0]:
            print(f"figure pil_lockstep_periods_per_s {(len(times) - 1) / (times[-1] - times[0]):.1f}"
                  f" ({a.target} {a.scalar}, {len(times)} States over {times[-1] - times[0]:.1f} s wall)")
    return summary()


def summary():
    """Prints the verdict of the checks so far; the exit status."""
    print(f"{'FAILED' if failures else 'passed'}: {failures} check(s) failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
