#!/usr/bin/python3
"""Processor in the loop, lockstep: tools/run-pil (the hil-mcu-pil-SCALAR image
under QEMU, SLCAN over its USART, the bridge — slcand + cangw by default, or
slcanpty — and hil-plant on vcan0 inside User-Mode Linux) against hil-sim on
the host.

  pil_test.py --root DIR --scalar fixed|float --duration S [--inject-faults]
              [--tolerance-rad TOL] [--target m4f|m3] [--scenario FILE] [--candump]
              [--bridge slcand|slcanpty] [--rx-wait wfi|spin]

Checks: run-pil exits 0; the plant's log.csv equals hil-sim's byte for byte in
every column the plant records (t, x, x_d, error, velocities, u, tau, delta;
theta_hat is the firmware's and the plant logs it as nan); with
--inject-faults, every malformed SLCAN line and bad-CRC State injected on the
serial side is counted by the firmware and none is applied (the log is still
hil-sim's). --tolerance-rad: instead of bit identity, max |x̄_pil - x̄_sim|
(x_err_rad) ≤ TOL, and says whether the logs are bit-identical anyway.
The image steps once per period (the plant's metrics.json periods; log.csv
holds one row per log period, e.g. every 10th at 10 kHz). --candump: the
frames candump recorded, decoded with the DBC (tools/decode-candump), are the
run's log: one new-data State and one Command per period, and at every
log.csv row the State's Position and Velocity are the wire integers of the
logged x and ẋ and the Command's U the wire integer of the logged u. Prints
the PIL lockstep throughput (periods per second of wall time, from candump's
time stamps of the first and last State).
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "hil"))
import support  # noqa: E402

TALLY = support.Tally()
check = TALLY.check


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


def wire(value, per_unit):
    """The bus codec's integer of a physical value: round half away from zero."""
    v = float(value) * per_unit
    return int(v + 0.5) if v >= 0 else -int(-v + 0.5)


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def compare_candump(root, pil):
    """candump's frames, decoded, against the plant's log.csv (see the module doc)."""
    decoded = os.path.join(pil, "decoded")
    subprocess.run([os.path.join(root, "tools/decode-candump"), os.path.join(pil, "candump.log"),
                    "--split-dir", decoded, "-o", os.devnull, "-q"], check=True)
    new_data = ("ok", "ok_some_lost")  # E2E: a re-sent State / repeated Command is "repeated"
    states = [r for r in read_rows(os.path.join(decoded, "State.csv")) if r["status"] in new_data]
    commands = [r for r in read_rows(os.path.join(decoded, "Command.csv"))
                if r["status"] in new_data]
    with open(os.path.join(pil, "metrics.json")) as f:
        metrics = json.load(f)
    periods, rate = metrics["periods"], metrics["control_rate_hz"]
    check(len(states) == periods and len(commands) == periods,
          f"candump: one new State and one new Command per period ({len(states)} States, "
          f"{len(commands)} Commands, {periods} periods)")
    log = read_rows(os.path.join(pil, "log.csv"))
    mismatches, first = 0, None
    for row in log:
        k = int(round(float(row["t_s"]) * rate))
        if k >= min(len(states), len(commands)):
            mismatches += 1
            continue
        st, cmd = states[k], commands[k]
        ok = (wire(st["Position"], 1e6) == wire(row["x_rad"], 1e6)
              and wire(st["Velocity"], 1e4) == wire(row["xdot_rad_s"], 1e4)
              and wire(cmd["U"], 1e6) == wire(row["u_Nm"], 1e6)
              and int(cmd["EchoCounter"]) == int(st["Counter"]))
        if not ok:
            mismatches += 1
            first = first or (k, st, cmd, row)
    if first:
        print(f"first candump/log difference at period {first[0]}:\n  State {first[1]}\n"
              f"  Command {first[2]}\n  log {first[3]}")
    check(len(log) > 1 and mismatches == 0,
          f"candump's States and Commands are the log's x, xdot and u at all {len(log)} log rows "
          f"(wire integers; {mismatches} differ)")


def main():
    ap = support.parser()
    ap.add_argument("--scalar", choices=("fixed", "float"), required=True)
    ap.add_argument("--duration", type=float, required=True)
    ap.add_argument("--scenario", default="scenarios/paper/example2_spsd.toml")
    ap.add_argument("--inject-faults", action="store_true")
    ap.add_argument("--tolerance-rad", type=float)
    ap.add_argument("--candump", action="store_true",
                    help="check candump's decoded frames against the log")
    ap.add_argument("--bridge", choices=("slcanpty", "slcand"),
                    help="tools/run-pil --bridge (default: run-pil's)")
    ap.add_argument("--rx-wait", choices=("wfi", "spin"),
                    help="tools/run-pil --rx-wait (default: run-pil's)")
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
        cmd += bridge_args(a)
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
            x = sim_rows[0].index("x_err_rad")
            worst = max((abs(float(p[x]) - float(q[x])) for p, q in zip(sim_rows[1:], pil_rows[1:])),
                        default=float("inf"))
            check(len(sim_rows) == len(pil_rows) > 1 and worst <= a.tolerance_rad,
                  f"PIL {a.scalar}: max |xbar - xbar_sim| = {worst:.3g} rad <= {a.tolerance_rad:g} rad "
                  f"over {len(sim_rows) - 1} rows ({'bit-identical' if sim_rows == pil_rows else 'not bit-identical'})")
        with open(os.path.join(pil, "firmware.json")) as f:
            fw = json.load(f)
        with open(os.path.join(pil, "metrics.json")) as f:
            periods = json.load(f)["periods"]
        check(fw.get("steps") == periods,
              f"the image stepped once per period ({fw.get('steps')} steps, {periods} periods)")
        if a.candump:
            compare_candump(a.root, pil)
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
                  f" ({a.target} {a.scalar}, {bridge_label(pil)}, {len(times)} States over "
                  f"{times[-1] - times[0]:.1f} s wall, load average {os.getloadavg()[0]:.2f})")
    return summary()


def bridge_args(a):
    """run-pil's --bridge / --rx-wait when the caller chose them."""
    out = []
    if a.bridge:
        out += ["--bridge", a.bridge]
    if a.rx_wait:
        out += ["--rx-wait", a.rx_wait]
    return out


def bridge_label(pil_dir):
    """'bridge B, image wait W' from the run's bridge.json."""
    try:
        with open(os.path.join(pil_dir, "bridge.json")) as f:
            b = json.load(f)
        return f"bridge {b['bridge']}, image wait {b['image_rx_wait']}"
    except (OSError, ValueError, KeyError):
        return "bridge ?"


def summary():
    """Prints the verdict of the checks so far; the exit status."""
    failures = len(TALLY.failures)
    print(f"{'FAILED' if failures else 'passed'}: {failures} check(s) failed")
    return TALLY.exit_status()


if __name__ == "__main__":
    sys.exit(main())
