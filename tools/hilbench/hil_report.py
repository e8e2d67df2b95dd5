"""tools/internal/hil-report RUN_DIR: finish a HIL run directory written by tools/run-hil.

- merges the firmware's per-step estimates (firmware.csv: theta_hat1..4) into
  the plant's log.csv, so the log has hil-sim's columns (the plant is the
  ground truth of x, u, tau; the estimates live in the firmware);
- computes the bus load of the recorded traffic (candump.log) as it would be
  on a classic CAN bus at 1 Mbit/s (worst-case bit stuffing), into bus.json;
- prints a summary of metrics.json, firmware.json and bus.json.

Exit codes: 0 ok, 2 missing/bad input (message names the file).
"""
import json
import os
import sys

from .codec import CAN_EFF_FLAG, frame_bits, parse_candump_line


def fail(msg):
    print(f"hil-report: {msg}", file=sys.stderr)
    sys.exit(2)


def figure(metrics, key, spec, unit=""):
    """A metrics.json figure as text; "n/a (reason)" when it is null (an empty window)."""
    value = metrics.get(key)
    if value is None:
        return f"n/a ({metrics.get(key + '_reason', 'absent')})"
    return f"{value:{spec}}" + (f" {unit}" if unit else "")


def merge_estimates(run_dir, rate_hz):
    fw_path = os.path.join(run_dir, "firmware.csv")
    log_path = os.path.join(run_dir, "log.csv")
    if not os.path.exists(fw_path):
        return 0
    by_step = {}
    with open(fw_path) as f:
        header = f.readline().strip().split(",")
        if header[:2] != ["step", "u_Nm"]:
            fail(f"{fw_path}: unexpected header {header}")
        for line in f:
            parts = line.rstrip("\n").split(",")
            if len(parts) == 6:
                by_step[int(parts[0])] = parts[2:6]
    with open(log_path) as f:
        lines = f.read().splitlines()
    cols = lines[0].split(",")
    try:
        t_col = cols.index("t_s")
        th_col = cols.index("theta_hat1")
    except ValueError:
        fail(f"{log_path}: missing t_s/theta_hat1 column")
    merged = 0
    out = [lines[0]]
    for line in lines[1:]:
        parts = line.split(",")
        step = int(round(float(parts[t_col]) * rate_hz))
        est = by_step.get(step)
        if est is not None:
            parts[th_col:th_col + 4] = est
            merged += 1
        out.append(",".join(parts))
    tmp = log_path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(out) + "\n")
    os.replace(tmp, log_path)
    return merged


def bus_load(run_dir, simulated_s):
    path = os.path.join(run_dir, "candump.log")
    if not os.path.exists(path):
        return None
    first = last = None
    frames = 0
    bits = 0
    per_id = {}
    with open(path) as f:
        for line in f:
            parsed = parse_candump_line(line)
            if parsed is None or parsed[4] not in ("data", "remote_frame"):
                continue
            time_text, _, can_id, data, _ = parsed
            t = float(time_text)
            first = t if first is None else first
            last = t
            frames += 1
            bits += frame_bits(len(data))
            id_text = (f"{can_id & 0x1FFFFFFF:08X}" if can_id & CAN_EFF_FLAG
                       else f"{can_id:03X}")
            per_id[id_text] = per_id.get(id_text, 0) + 1
    if frames < 2 or last <= first:
        return {"frames": frames}
    span = last - first
    return {
        "frames": frames,
        "span_s": span,
        "frames_per_s": frames / span,
        "bits_per_s_worst_case_stuffing": bits / span,
        "load_at_1Mbit_percent": 100.0 * bits / span / 1e6,
        "frames_by_id": per_id,
        # The same traffic at the scenario's own rate (lockstep runs faster or
        # slower than real time; this is what a real bus would have to carry).
        "simulated_s": simulated_s,
        "load_at_1Mbit_percent_at_scenario_rate": 100.0 * bits / simulated_s / 1e6,
    }


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    run_dir = sys.argv[1]
    metrics_path = os.path.join(run_dir, "metrics.json")
    if not os.path.exists(metrics_path):
        fail(f"{metrics_path}: no such file (did the plant run?)")
    with open(metrics_path) as f:
        metrics = json.load(f)
    rate = metrics.get("control_rate_hz", 1000.0)
    merged = merge_estimates(run_dir, rate)
    load = bus_load(run_dir, float(metrics.get("duration_s", 0)) or 1.0)
    if load is not None:
        with open(os.path.join(run_dir, "bus.json"), "w") as f:
            json.dump(load, f, indent=2)
    fw = {}
    fw_path = os.path.join(run_dir, "firmware.json")
    if os.path.exists(fw_path):
        with open(fw_path) as f:
            fw = json.load(f)

    print(f"run: {metrics.get('scenario')} ({metrics.get('controller')}), {metrics.get('mode')}, "
          f"{rate:.0f} Hz, {metrics.get('duration_s')} s")
    print(f"  RMS x_err after 5 s {figure(metrics, 'rms_error_after_5s_rad', '.3e', 'rad')}, "
          f"max after 5 s {figure(metrics, 'max_abs_error_after_5s_rad', '.3e', 'rad')}")
    sat = metrics.get("saturated_fraction")
    print(f"  peak |u| {figure(metrics, 'peak_abs_u_Nm', '.4g', 'N*m')}, peak |tau| "
          f"{figure(metrics, 'peak_abs_tau_Nm', '.4g', 'N*m')} (T = {metrics['T_Nm']} N*m), "
          f"saturated " + (f"{100 * sat:.2f} % of periods" if sat is not None else "n/a"))
    t = metrics.get("timing", {})
    if "command_latency_p99_us" in t:
        print(f"  command latency p50 {t['command_latency_p50_us']:.0f} us, p99 "
              f"{t['command_latency_p99_us']:.0f} us, p99.9 {t['command_latency_p999_us']:.0f} us, "
              f"max {t['command_latency_max_us']:.0f} us")
    b = t.get("bus", {})
    if b:
        print(f"  plant: {b.get('commands_applied')} commands applied, {b.get('commands_rejected')} "
              f"rejected, {b.get('unknown_ids')} unknown ids, {b.get('states_resent')} states re-sent")
    if fw:
        print(f"  firmware: {fw.get('steps')} steps, {fw.get('rejected_frames')} frames rejected, "
              f"{fw.get('stale_periods')} stale periods, heap allocations in loop "
              f"{fw.get('heap_allocations_in_loop')}, page faults in loop {fw.get('page_faults_in_loop')}")
        ft = fw.get("timing")
        if ft:
            w = ft["wake_latency"]
            print(f"  firmware wake latency p50 {w['p50_us']:.0f} us, p99 {w['p99_us']:.0f} us, "
                  f"p99.9 {w['p999_us']:.0f} us, max {w['max_us']:.0f} us; overrun periods "
                  f"{ft.get('overrun_periods')} of {ft.get('periods')}")
    if load and "load_at_1Mbit_percent" in load:
        nominal = load["load_at_1Mbit_percent_at_scenario_rate"]
        print(f"  bus: {load['frames']} frames, {load['frames_per_s']:.0f} frames/s as recorded "
              f"({load['load_at_1Mbit_percent']:.1f} % of 1 Mbit/s); at the scenario's rate the "
              f"same traffic is {nominal:.1f} % of a 1 Mbit/s CAN bus"
              + (" - beyond what a real bus carries" if nominal > 100 else ""))
    if merged:
        print(f"  merged firmware estimates into {merged} log rows")
