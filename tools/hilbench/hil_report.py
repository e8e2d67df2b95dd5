"""tools/internal/hil-report RUN_DIR: finish a HIL run directory written by tools/run-hil.

- merges the firmware's per-step estimates (firmware.csv: theta_hat1..4) into
  the plant's log.csv, so the log has hil-sim's columns (the plant is the
  ground truth of x, u, tau; the estimates live in the firmware);
- checks the bus record (candump.log): it must hold every State the plant sent
  (re-sends included) and every Command the firmware sent; the result goes into
  metrics.json ("bus_record") and a mismatch is an error with both numbers;
- computes the load of the loop's traffic on a classic CAN bus at 1 Mbit/s
  (worst-case bit stuffing) from those counters and the frame lengths (never
  from the record, which a stalled recorder can cut), into bus.json;
- prints a summary of metrics.json, firmware.json and bus.json.

A killed run (docs/records.md) has no metrics.json: its log.csv.part (and
firmware.csv.part) hold every row up to ~50 ms before the kill. hil-report then
recomputes the metrics from those rows (over the logged periods), writes them to
metrics.json with "run_status": "cut", says so, and exits 5.

Exit codes: 0 ok, 1 the bus record is incomplete, 2 missing/bad input (message names the
file), 5 the run was cut (metrics recomputed from its rows).
"""
import json
import os
import sys

from .codec import CAN_EFF_FLAG, Dbc, frame_bits, parse_candump_line


def fail(msg):
    print(f"hil-report: {msg}", file=sys.stderr)
    sys.exit(2)


def figure(metrics, key, spec, unit=""):
    """A metrics.json figure as text; "n/a (reason)" when it is null (an empty window)."""
    value = metrics.get(key)
    if value is None:
        return f"n/a ({metrics.get(key + '_reason', 'absent')})"
    return f"{value:{spec}}" + (f" {unit}" if unit else "")


def record_path(run_dir, name):
    """DIR/NAME, or DIR/NAME.part when only a cut run's record exists (None if neither)."""
    for candidate in (name, name + ".part"):
        path = os.path.join(run_dir, candidate)
        if os.path.exists(path):
            return path
    return None


def complete_lines(path):
    """The file's lines, without a last line cut mid-row (no newline at its end)."""
    with open(path) as f:
        text = f.read()
    if text and not text.endswith("\n"):
        text = text[:text.rfind("\n") + 1]
    return text.splitlines()


def recompute_metrics(run_dir):
    """metrics.json's figures from a cut run's log rows (every logged period), or fail."""
    log_path = record_path(run_dir, "log.csv")
    if log_path is None:
        fail(f"{os.path.join(run_dir, 'metrics.json')}: no such file, and no log.csv(.part) "
             f"to recompute it from (did the plant run?)")
    lines = complete_lines(log_path)
    if len(lines) < 2:
        fail(f"{log_path}: no complete row")
    cols = lines[0].split(",")
    rows = [dict(zip(cols, line.split(","))) for line in lines[1:]]
    t = [float(r["t_s"]) for r in rows]
    err = [float(r["x_err_rad"]) for r in rows]
    u = [abs(float(r["u_Nm"])) for r in rows]
    tau = [abs(float(r["tau_Nm"])) for r in rows]
    after = [e for ti, e in zip(t, err) if ti >= 5.0]
    rate = 1.0 / (t[1] - t[0]) if len(t) > 1 and t[1] > t[0] else None
    m = {"scenario": None, "controller": None, "mode": None, "control_rate_hz": rate,
         "duration_s": None, "run_status": "cut",
         "cut_after_s": t[-1], "log_rows": len(rows),
         "recomputed_from": os.path.basename(log_path),
         "rms_error_rad": (sum(e * e for e in err) / len(err)) ** 0.5,
         "rms_error_after_5s_rad": (sum(e * e for e in after) / len(after)) ** 0.5 if after else None,
         "max_abs_error_after_5s_rad": max(abs(e) for e in after) if after else None,
         "peak_abs_u_Nm": max(u), "peak_abs_tau_Nm": max(tau),
         "final_abs_error_rad": abs(err[-1]), "T_Nm": None}
    if not after:
        m["rms_error_after_5s_rad_reason"] = "no period after 5 s"
    return m


def merge_estimates(run_dir, rate_hz):
    fw_path = record_path(run_dir, "firmware.csv")
    log_path = record_path(run_dir, "log.csv")
    if fw_path is None or log_path is None:
        return 0
    by_step = {}
    fw_lines = complete_lines(fw_path)
    header = fw_lines[0].split(",") if fw_lines else []
    if header[:2] != ["step", "u_Nm"]:
        fail(f"{fw_path}: unexpected header {header}")
    for line in fw_lines[1:]:
        parts = line.split(",")
        if len(parts) >= 6:  # step, u_Nm, theta_hat1..4[, safe]
            by_step[int(parts[0])] = parts[2:6]
    lines = complete_lines(log_path)
    cols = lines[0].split(",")
    try:
        t_col = cols.index("t_s")
        th_col = cols.index("theta_hat1")
    except ValueError:
        fail(f"{log_path}: missing t_s/theta_hat1 column")
    merged = 0
    out = [lines[0]]
    last = None
    for line in lines[1:]:
        parts = line.split(",")
        step = int(round(float(parts[t_col]) * rate_hz))
        est = by_step.get(step)
        # A period the firmware did not step on (its State was lost: the fault
        # stage) keeps the estimates of its last step, as they are in the task.
        if est is None:
            est = last
        last = est
        if est is not None:
            parts[th_col:th_col + 4] = est
            merged += 1
        out.append(",".join(parts))
    tmp = log_path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(out) + "\n")
    os.replace(tmp, log_path)
    return merged


def record_counts(run_dir, dbc):
    """Frames in candump.log by message name ({} per name) and by id, or None without it."""
    path = os.path.join(run_dir, "candump.log")
    if not os.path.exists(path):
        return None
    by_name, by_id = {}, {}
    with open(path) as f:
        for line in f:
            parsed = parse_candump_line(line)
            if parsed is None or parsed[4] not in ("data", "remote_frame"):
                continue
            can_id = parsed[2]
            id_text = (f"{can_id & 0x1FFFFFFF:08X}" if can_id & CAN_EFF_FLAG
                       else f"{can_id:03X}")
            by_id[id_text] = by_id.get(id_text, 0) + 1
            msg = dbc.message_of(can_id)
            name = msg.name if msg else "unknown"
            by_name[name] = by_name.get(name, 0) + 1
    return {"by_name": by_name, "by_id": by_id}


def check_record(counts, metrics, fw):
    """Whether the record holds every State the plant sent (re-sends included) and every
    Command the firmware sent: {complete, numbers..., problem}."""
    bus = metrics.get("timing", {}).get("bus", {})
    states_sent = bus.get("states_sent")
    commands_sent = fw.get("commands_sent")
    rec = {"periods": metrics.get("periods"),
           "states_in_record": counts["by_name"].get("State", 0),
           "states_sent": states_sent, "states_resent": bus.get("states_resent"),
           "commands_in_record": counts["by_name"].get("Command", 0),
           "commands_sent": commands_sent}
    problems = []
    if states_sent is None:
        problems.append("metrics.json has no states_sent counter to check the record against")
    elif rec["states_in_record"] != states_sent:
        problems.append(f"candump.log holds {rec['states_in_record']} State frames, the plant "
                        f"sent {states_sent} ({rec['periods']} periods, "
                        f"{rec['states_resent']} re-sent)")
    if commands_sent is None:
        problems.append("firmware.json has no commands_sent counter to check the record against")
    elif rec["commands_in_record"] != commands_sent:
        problems.append(f"candump.log holds {rec['commands_in_record']} Command frames, the "
                        f"firmware sent {commands_sent}")
    rec["complete"] = not problems
    if problems:
        rec["problem"] = "bus record incomplete: " + "; ".join(problems)
    return rec


def bus_load(metrics, fw, dbc):
    """The load of the loop's traffic on a 1 Mbit/s classic CAN bus at the scenario's rate,
    from the senders' counters and the frame lengths (never from the record, which a
    stalled recorder may have cut): States (re-sends included) and Commands."""
    bus = metrics.get("timing", {}).get("bus", {})
    states, commands = bus.get("states_sent"), fw.get("commands_sent")
    rate = metrics.get("control_rate_hz")
    periods = metrics.get("periods")
    if states is None or commands is None or not rate or not periods:
        return None
    simulated_s = periods / rate
    bits = (states * frame_bits(dbc.message("State").dlc)
            + commands * frame_bits(dbc.message("Command").dlc))
    return {
        "source": "senders' counters x frame lengths (worst-case bit stuffing)",
        "states_sent": states, "states_resent": bus.get("states_resent"),
        "commands_sent": commands, "periods": periods, "simulated_s": simulated_s,
        "bits_per_s_at_scenario_rate": bits / simulated_s,
        "load_at_1Mbit_percent_at_scenario_rate": 100.0 * bits / simulated_s / 1e6,
    }


def write_json_atomically(path, obj):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=2)
    os.replace(tmp, path)


def print_run(metrics, rate):
    """The run's figures (metrics.json) and the plant's timing."""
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


def print_firmware(fw):
    """The firmware's counters and its loop timing (firmware.json)."""
    print(f"  firmware: {fw.get('steps')} steps, {fw.get('rejected_frames')} frames rejected, "
          f"{fw.get('stale_periods')} stale periods, heap allocations in loop "
          f"{fw.get('heap_allocations_in_loop')}, page faults in loop {fw.get('page_faults_in_loop')}")
    ft = fw.get("timing")
    if ft and "state_to_command" in ft:  # event-triggered
        w = ft["state_to_command"]
        print(f"  firmware (event-triggered) State -> Command p50 {w['p50_us']:.0f} us, p99 "
              f"{w['p99_us']:.0f} us, max {w['max_us']:.0f} us; overrun periods "
              f"{ft.get('overrun_periods')} of {ft.get('periods')}, stale waits "
              f"{ft.get('stale_waits')}")
    elif ft:
        w = ft["wake_latency"]
        print(f"  firmware wake latency p50 {w['p50_us']:.0f} us, p99 {w['p99_us']:.0f} us, "
              f"p99.9 {w['p999_us']:.0f} us, max {w['max_us']:.0f} us; overrun periods "
              f"{ft.get('overrun_periods')} of {ft.get('periods')}")


def print_bus(load, record):
    """Bus load from the counters and the candump record's check."""
    if load:
        nominal = load["load_at_1Mbit_percent_at_scenario_rate"]
        print(f"  bus: {load['states_sent']} States ({load['states_resent']} of them re-sent) "
              f"+ {load['commands_sent']} Commands over {load['periods']} periods: at the "
              f"scenario's rate {nominal:.1f} % of a 1 Mbit/s CAN bus (from the counters and "
              f"frame lengths)" + (" - beyond what a real bus carries" if nominal > 100 else ""))
    if record is not None:
        if record["complete"]:
            print(f"  bus record: complete, candump.log holds all {record['states_in_record']} "
                  f"States and {record['commands_in_record']} Commands sent")
        else:
            print(f"hil-report: ERROR: {record['problem']}", file=sys.stderr)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    run_dir = sys.argv[1]
    metrics_path = os.path.join(run_dir, "metrics.json")
    cut = not os.path.exists(metrics_path)
    if cut:
        metrics = recompute_metrics(run_dir)
        write_json_atomically(metrics_path, metrics)
    else:
        with open(metrics_path) as f:
            metrics = json.load(f)
    rate = metrics.get("control_rate_hz") or 1000.0
    merged = merge_estimates(run_dir, rate)
    fw = {}
    fw_path = os.path.join(run_dir, "firmware.json")
    if os.path.exists(fw_path):
        with open(fw_path) as f:
            fw = json.load(f)
    dbc = Dbc()
    load = bus_load(metrics, fw, dbc)
    counts = record_counts(run_dir, dbc)
    record = check_record(counts, metrics, fw) if counts is not None else None
    if record is not None:
        metrics["bus_record"] = record
        write_json_atomically(metrics_path, metrics)
    if load is not None or counts is not None:
        with open(os.path.join(run_dir, "bus.json"), "w") as f:
            json.dump(dict(load or {}, record=counts, record_check=record), f, indent=2)

    print_run(metrics, rate)
    if fw:
        print_firmware(fw)
    print_bus(load, record)
    if merged:
        print(f"  merged firmware estimates into {merged} log rows")
    if cut:
        print(f"hil-report: the run was cut at t = {metrics['cut_after_s']} s (no metrics.json: "
              f"a process was killed); metrics recomputed from the {metrics['log_rows']} rows of "
              f"{metrics['recomputed_from']}", file=sys.stderr)
        return 5
    return 1 if record is not None and not record["complete"] else 0
