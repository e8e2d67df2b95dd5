#!/usr/bin/python3
"""End-to-end tests of the HIL loop on vcan0 (CTest label `vcan`).

Run inside an environment that has vcan0 (tools/internal/ctest-vcan boots User-Mode
Linux where the host kernel has no CAN). Each subcommand is one CTest test:

  lockstep SCENARIO DURATION   firmware + plant over vcan0 in lockstep give a
                               log bit-identical to hil-sim's; candump's
                               record decodes to the plant's states/commands
  realtime SCENARIO DURATION   event-triggered real time against a minimal paced
    [--z00 Z00] [--out DIR]    vcan round trip of the same boot; with --z00, the
                               real-time acceptance (tools/realtime-report gates,
                               no skip)
  faults SCENARIO              cansend of FaultInject changes Δ live; frames
                               with a wrong CRC, counter, length or unknown id
                               are counted and never applied
Exit: 0 pass, 1 fail (message says what), 77 skip.
"""
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import support  # noqa: E402
from support import check, fail  # noqa: E402,F401  (link_faults_test uses H.check)

ARGS = None


def report(line):
    """Prints a figure and appends it to the build tree's HIL report, which
    tools/test prints at the end (CTest shows no output of passing tests)."""
    print(line, flush=True)
    path = os.path.join(os.path.dirname(os.path.abspath(ARGS.bin)), "hil_test_report.txt")
    with open(path, "a") as f:
        f.write(f"[{ARGS.cmd} {os.path.basename(ARGS.scenario)}] {line}\n")


def tool(name):
    return os.path.join(ARGS.root, "tools", name)


def binary(name):
    return os.path.join(ARGS.bin, name)


def load_codec():
    """tools/hilbench/codec.py, the tools' protocol codec."""
    sys.path.insert(0, os.path.join(ARGS.root, "tools"))
    from hilbench import codec
    return codec


def read_metrics(d):
    with open(os.path.join(d, "metrics.json")) as f:
        return json.load(f)


def fig(m, key, spec=".3e"):
    """A metrics.json figure as text; "n/a" when null (its window holds no period)."""
    return "n/a" if m.get(key) is None else f"{m[key]:{spec}}"


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def drain_candump(cap, path, quiet_s=1.0, limit_s=300):
    """Stops candump once it has written its backlog: its output has not grown for quiet_s
    (at most limit_s), then SIGINT, on which it closes its output."""
    last, still_since, t_end = -1, None, time.monotonic() + limit_s
    while cap.poll() is None and time.monotonic() < t_end:
        size = os.path.getsize(path)
        if size != last:
            last, still_since = size, time.monotonic()
        elif time.monotonic() - still_since >= quiet_s:
            break
        time.sleep(0.2)
    if cap.poll() is None:
        cap.send_signal(signal.SIGINT)
    try:
        cap.wait(timeout=30)
    except subprocess.TimeoutExpired:
        cap.kill()
        cap.wait()


def run_pair(scenario, out, mode, duration, candump=False, during=None, plant_extra=(),
             scalar="double", rate=None, fw_extra=(), during_candump=None):
    """Starts hil-firmware then hil-plant on vcan0; returns (plant_rc, fw_rc).

    candump records for the whole run (no -T: a stall must not end it) and is stopped once
    both processes ended and it drained its backlog; during_candump(candump_popen) runs
    while the loop does (tests that stall or kill the recorder)."""
    rate_args = ["--rate", str(rate)] if rate else []
    os.makedirs(out, exist_ok=True)
    cap = None
    if candump:
        cap_path = os.path.join(out, "candump.log")
        cap_file = open(cap_path, "w")
        cap = subprocess.Popen(["candump", "-L", "-r", "16777216", "vcan0"],
                               stdout=cap_file, stderr=subprocess.DEVNULL)
        time.sleep(0.3)
    fw = subprocess.Popen([binary("hil-firmware"), scenario, "--iface", "vcan0", f"--{mode}",
                           "--out", out, "--quiet", "--scalar", scalar] + rate_args +
                          (["--rt"] if mode == "realtime" else []) + list(fw_extra))
    plant_cmd = [binary("hil-plant"), scenario, "--iface", "vcan0", f"--{mode}", "--out", out,
                 "--duration", str(duration), "--quiet"] + rate_args + list(plant_extra)
    if mode == "realtime":
        plant_cmd.append("--rt")
    plant = subprocess.Popen(plant_cmd)
    if during:
        during()
    if during_candump and cap:
        during_candump(cap)
    plant_rc = plant.wait(timeout=3600)
    try:
        fw_rc = fw.wait(timeout=20)
    except subprocess.TimeoutExpired:
        fw.kill()
        fw_rc = fw.wait()
    if cap:
        drain_candump(cap, cap_path)
        cap_file.close()
    return plant_rc, fw_rc


def hil_report(out):
    subprocess.run([tool("internal/hil-report"), out], check=True)


def compare_candump(out):
    """Decodes candump's record with the DBC and checks it against the plant's log."""
    decoded = os.path.join(out, "decoded")
    subprocess.run([tool("decode-candump"), os.path.join(out, "candump.log"),
                    "--split-dir", decoded, "-o", os.devnull, "--summary-json",
                    os.path.join(out, "decode_summary.json"), "-q"], check=True)
    with open(os.path.join(out, "decode_summary.json")) as f:
        summary = json.load(f)
    print(f"decode summary: {json.dumps(summary)[:400]}")
    # Lockstep re-sends a State when an answer is late, and the firmware then
    # repeats its Command: the decoder marks those "repeated" (E2E); the new
    # ones are one per period, in period order.
    new_data = ("ok", "ok_some_lost")
    states = [r for r in read_rows(os.path.join(decoded, "State.csv")) if r["status"] in new_data]
    commands = [r for r in read_rows(os.path.join(decoded, "Command.csv"))
                if r["status"] in new_data]
    log = read_rows(os.path.join(out, "log.csv"))
    n = len(log)
    check(len(states) >= n and len(commands) >= n,
          f"candump holds {len(states)} State and {len(commands)} Command frames for {n} periods")
    pos_key = next(k for k in states[0] if k.lower().startswith("position"))
    u_key = next(k for k in commands[0] if k.lower() in ("u", "u_nm") or k.lower().startswith("u"))
    worst_x = max(abs(float(states[i][pos_key]) - float(log[i]["x_rad"])) for i in range(n))
    worst_u = max(abs(float(commands[i][u_key]) - float(log[i]["u_Nm"])) for i in range(n))
    # State position is quantized to 1e-6 rad on the bus; the log has the
    # plant's unquantized x. The command the plant applied is the decoded one.
    check(worst_x <= 0.5e-6 + 1e-9, f"candump states match the plant's x within the 1 urad "
          f"quantum (worst {worst_x:.2e} rad)")
    check(worst_u <= 1e-6, f"candump commands match the plant's u (worst {worst_u:.2e} N*m)")


# --- the record as a third-party tool reads it: python-can's log reader and a DBC
# reading of our own (not tools/hilbench's codec) --------------------------------------

def read_dbc_independently(path):
    """{node-0 id: (name, [(signal, start, length, signed, factor, offset)])} from the BO_
    and SG_ lines (Intel byte order only, which is all the bench uses)."""
    import re
    bo = re.compile(r"^BO_\s+(\d+)\s+(\w+)\s*:")
    sg = re.compile(r"^\s+SG_\s+(\w+)\s*:\s*(\d+)\|(\d+)@1([+-])\s*\(([^,]+),([^)]+)\)")
    messages, current = {}, None
    with open(path) as f:
        for line in f:
            m = bo.match(line)
            if m:
                current = messages[int(m.group(1))] = (m.group(2), [])
                continue
            m = sg.match(line)
            if m and current is not None:
                current[1].append((m.group(1), int(m.group(2)), int(m.group(3)),
                                   m.group(4) == "-", float(m.group(5)), float(m.group(6))))
            elif not line.strip():
                current = None
    return messages


def decode_independently(messages, can_id, data):
    name, signals = messages[can_id & ~0xF]
    word = int.from_bytes(bytes(data), "little")
    values = {}
    for sig, start, length, signed, factor, offset in signals:
        raw = (word >> start) & ((1 << length) - 1)
        if signed and raw >> (length - 1):
            raw -= 1 << length
        values[sig] = raw * factor + offset
    return name, values


def compare_candump_python_can(out):
    """candump.log read with python-can (can.LogReader) and decoded with the DBC read above
    matches log.csv within half an LSB for every State and Command signal log.csv holds
    (Position ~ x_rad, Velocity ~ xdot_rad_s, U ~ u_Nm); Counter = period mod 16,
    EchoCounter = the State's Counter, the Command flags clear; re-sends (same Counter
    again) skipped."""
    import can
    messages = read_dbc_independently(os.path.join(ARGS.root, "common", "protocol",
                                                   "hil_bench.dbc"))
    lsb = {(n, sig[0]): sig[4] for n, sigs in messages.values() for sig in sigs}
    states, commands = [], []
    for msg in can.LogReader(os.path.join(out, "candump.log")):
        if msg.is_error_frame or msg.is_remote_frame or (msg.arbitration_id & ~0xF) not in messages:
            continue
        name, values = decode_independently(messages, msg.arbitration_id, msg.data)
        seq = states if name == "State" else commands if name == "Command" else None
        if seq is not None and (not seq or seq[-1]["Counter"] != values["Counter"]):
            seq.append(values)
    log = read_rows(os.path.join(out, "log.csv"))
    n = len(log)
    check(len(states) >= n and len(commands) >= n, f"python-can: {len(states)} new States, "
          f"{len(commands)} new Commands for {n} periods")
    pairs = (("State", "Position", states, "x_rad"), ("State", "Velocity", states, "xdot_rad_s"),
             ("Command", "U", commands, "u_Nm"))
    for msg_name, sig, seq, column in pairs:
        half = 0.5 * lsb[(msg_name, sig)]
        worst = max(abs(seq[i][sig] - float(log[i][column])) for i in range(n))
        check(worst <= half * (1 + 1e-6), f"python-can + own DBC reading: {msg_name}.{sig} "
              f"matches log.csv {column} within half an LSB ({half:g}): worst {worst:.3g}")
    check(all(int(states[i]["Counter"]) == i % 16 for i in range(n)),
          "State.Counter = period mod 16 in every period")
    check(all(int(commands[i]["EchoCounter"]) == int(states[i]["Counter"]) for i in range(n)),
          "Command.EchoCounter = the State's Counter in every period")
    flags = ("SafeState", "StateStale", "InputRejected", "Overrun")
    check(all(commands[i][f] == 0 for i in range(n) for f in flags),
          "Command flags clear in every period (lockstep, no fault)")


def cmd_lockstep(a):
    work = tempfile.mkdtemp(prefix="hil-lockstep-")
    sim = os.path.join(work, "sim")
    hil = os.path.join(work, "hil")
    subprocess.run([binary("hil-sim"), a.scenario, "--out", sim, "--duration", str(a.duration),
                    "--quiet", "--scalar", a.scalar], check=True, stdout=subprocess.DEVNULL)
    t0 = time.time()
    prc, frc = run_pair(a.scenario, hil, "lockstep", a.duration, candump=a.candump,
                        scalar=a.scalar)
    wall = time.time() - t0
    check(prc == 0 and frc == 0, f"plant and firmware exit 0 (got {prc}, {frc})")
    report(f"lockstep ({a.scalar}): {a.duration} s simulated in {wall:.1f} s wall "
           f"({a.duration / wall:.2f} sim s per wall s)")
    hil_report(hil)
    with open(os.path.join(sim, "log.csv"), "rb") as f:
        sim_log = f.read()
    with open(os.path.join(hil, "log.csv"), "rb") as f:
        hil_log = f.read()
    if sim_log != hil_log:
        for i, (x, y) in enumerate(zip(sim_log.splitlines(), hil_log.splitlines())):
            if x != y:
                print(f"first difference at line {i + 1}:\n  sim: {x[:200]}\n  hil: {y[:200]}")
                break
    check(sim_log == hil_log, f"log.csv over vcan0 is bit-identical to hil-sim's "
          f"({len(sim_log.splitlines()) - 1} rows)")
    report(f"lockstep: log.csv bit-identical to hil-sim's ({len(sim_log.splitlines()) - 1} rows)")
    ms, mh = read_metrics(sim), read_metrics(hil)
    for key in ("rms_error_rad", "rms_error_after_5s_rad", "peak_abs_u_Nm", "peak_abs_tau_Nm",
                "saturated_fraction", "periods"):
        check(ms[key] == mh[key], f"metrics {key} identical ({mh[key]})")
    with open(os.path.join(hil, "firmware.json")) as f:
        fw = json.load(f)
    check(fw["heap_allocations_in_loop"] == 0,
          f"firmware: 0 heap allocations over {fw['loop_periods']} periods")
    # The lean period: one receive + one send per side (status frames every 100 periods and
    # the start exchange are the rest).
    fw_calls = fw["bus_system_calls_in_loop"] / max(fw["loop_periods"], 1)
    plant_calls = mh["timing"]["bus_system_calls"] / max(mh["periods"], 1)
    report(f"lockstep: socket system calls per period: firmware {fw_calls:.3f}, plant "
           f"{plant_calls:.3f}")
    check(fw_calls <= 2.02 and plant_calls <= 2.05,
          f"2 socket system calls per side per period (firmware {fw_calls:.3f}, plant "
          f"{plant_calls:.3f})")
    if a.candump:
        compare_candump(hil)
        compare_candump_python_can(hil)
        replay_record(hil, mh["periods"])
    shutil.rmtree(work, ignore_errors=True)


def replay_record(out, periods):
    """hil-replay on the run directory (its candump.log, scenario.json and firmware.json's
    scalar): the firmware's task on the recorded States sends every recorded Command again,
    bit for bit."""
    t0 = time.time()
    r = subprocess.run([binary("hil-replay"), out], capture_output=True, text=True)
    wall = time.time() - t0
    last = r.stdout.strip().splitlines()[-1] if r.stdout.strip() else ""
    if r.returncode != 0:
        print(r.stdout + r.stderr)
    check(r.returncode == 0 and
          last == f"{periods} Commands replayed, {periods} identical, first difference: none",
          f"hil-replay on the record: {last!r} (exit {r.returncode}, {wall:.2f} s)")


def with_compensation(scenario, work, latency_s):
    """A copy of `scenario` with [controller] latency_compensation = "measured" (start value
    latency_s), in work/."""
    with open(scenario) as f:
        text = f.read()
    keys = (f'latency_compensation = "measured"\nlatency_compensation_s = {latency_s:.6f}\n')
    assert "[controller]\n" in text, scenario
    path = os.path.join(work, os.path.basename(scenario).replace(".toml", "_compensated.toml"))
    with open(path, "w") as f:
        f.write(text.replace("[controller]\n", "[controller]\n" + keys, 1))
    return path


def realtime_run(a, scenario, work, name, rate_args):
    """hil-sim reference + one event-triggered real-time run; returns (run dir, sim dir)."""
    sim = os.path.join(work, f"sim-{name}")
    hil = os.path.join(work, name)
    subprocess.run([binary("hil-sim"), scenario, "--out", sim, "--duration", str(a.duration),
                    "--quiet"] + rate_args, check=True, stdout=subprocess.DEVNULL)
    prc, frc = run_pair(scenario, hil, "realtime", a.duration, candump=a.report, rate=a.rate,
                        fw_extra=["--no-overrun-safe-state"] if a.no_overrun_safe_state else [])
    check(prc == 0 and frc == 0, f"{name}: plant and firmware exit 0 (got {prc}, {frc})")
    hil_report(hil)
    return hil, sim


def measure_round_trip(path, rate_hz):
    """vcan-pingpong's minimal paced round trip (one write, one blocking read per side),
    5000 rounds at rate_hz; returns its "rtt" figures [us] (the JSON stays at path)."""
    subprocess.run([binary("vcan-pingpong"), "--rounds", "5000", "--interval-us",
                    str(int(round(1e6 / rate_hz))), "--rt", "--json", path], check=True)
    with open(path) as f:
        return json.load(f)["rtt"]


# The plant's own timer: its wake latency p99 above one period means the host starved the
# VM during the run (the plant's wake is not the loop's doing: it sleeps on its own clock).
DISTURBED_WAKE_P99_PERIODS = 1.0
# ... or the minimal round trip's p99 moved by more than the latency gate's 1.3x between the
# measurements before and after the run.
FLOOR_DRIFT_LIMIT = 1.3
# Attempts at most: a retry only after gates failed on a disturbed host.
REALTIME_ATTEMPTS = 3


def realtime_attempt(a, work):
    """One acceptance attempt in work/; returns (gates held, host disturbed, summary)."""
    os.makedirs(work, exist_ok=True)
    rate_args = ["--rate", str(a.rate)] if a.rate else []
    rate = a.rate or 1000
    pp = measure_round_trip(os.path.join(work, "pingpong_before.json"), rate)
    report(f"real time: minimal {rate:g} Hz-paced vcan round trip p50 {pp['p50_us']:.0f} us, "
           f"p99 {pp['p99_us']:.0f} us (same boot, before the runs)")
    scenario = a.scenario
    if a.z00:
        design = json.loads(subprocess.run([binary("hil-sim"), a.scenario, "--check", "--json"]
                                           + rate_args, check=True, capture_output=True,
                                           text=True).stdout)
        edge_us = 1e6 * design["max_latency_s"]
        # On by default: under UML the loop's latency tail (p99.9, VM stalls) lies beyond
        # the edge even when the round trip's p99 does not (docs/timing.md).
        compensate = a.compensation == "on" or (a.compensation == "auto" and
                                                pp["p99_us"] >= edge_us)
        report(f"real time: latency edge at this rate {edge_us:.0f} us (design check); round "
               f"trip p99 {pp['p99_us']:.0f} us: compensation {'on' if compensate else 'off'} "
               f"(--compensation {a.compensation})")
        if compensate:
            scenario = with_compensation(a.scenario, work, 1e-6 * pp["p50_us"])
    hil, sim = realtime_run(a, scenario, work, "spsd" if a.z00 else "run", rate_args)
    # The floor the loop's latency is compared with: the minimal round trip measured just
    # before and just after the run, averaged, so that the VM's load drifting during the
    # run's minutes moves both sides of the ratio alike.
    after = measure_round_trip(os.path.join(work, "pingpong_after.json"), rate)
    report(f"real time: minimal round trip after the run p50 {after['p50_us']:.0f} us, "
           f"p99 {after['p99_us']:.0f} us")
    pingpong = os.path.join(work, "pingpong.json")
    with open(pingpong, "w") as f:
        json.dump({"rtt": {k: 0.5 * (pp[k] + after[k]) for k in ("p50_us", "p99_us")},
                   "before": pp, "after": after}, f, indent=1)
    m = read_metrics(hil)
    t = m["timing"]
    check(t["command_latency_samples"] > 0,
          f"latency measured for {t['command_latency_samples']} commands over {m['periods']} "
          "plant periods")
    wake_p99_us = [t["plant_wake_latency"]["p99_us"]]
    # Latency: p50 and p99 within 1.3x of the minimal round trip (1.06-1.09x measured on an
    # idle VM, with a period that reads no clock and reads its backlog whole).
    gates = ["--max-saturated", "0.001", "--max-rms-ratio", "2",
             "--max-latency-ratio", "1.3", "--max-latency-p99-ratio", "1.3"]
    if a.z00:
        z_scenario = with_compensation(a.z00, work, 1e-6 * pp["p50_us"]) \
            if scenario != a.scenario else a.z00
        z_hil, z_sim = realtime_run(a, z_scenario, work, "z00", rate_args)
        wake_p99_us.append(read_metrics(z_hil)["timing"]["plant_wake_latency"]["p99_us"])
        r = subprocess.run([tool("realtime-report"), z_hil, "--lockstep", z_sim, "--pingpong",
                            pingpong], capture_output=True, text=True)
        print(r.stdout + r.stderr)
        gates += ["--rms-below", f"{z_hil}:0.2"]
    if a.report:
        gates = []
    r = subprocess.run([tool("realtime-report"), hil, "--lockstep", sim, "--pingpong", pingpong,
                        "--png", os.path.join(hil, "timing.png"),
                        "--json", os.path.join(hil, "realtime_report.json")] + gates,
                       capture_output=True, text=True)
    print(r.stdout + r.stderr)
    for line in r.stdout.splitlines():
        report(f"real time: {line.strip()}")
    if a.report:
        with open(os.path.join(hil, "bus.json")) as f:
            bus = json.load(f)
        report(f"real time: bus {bus['load_at_1Mbit_percent_at_scenario_rate']:.1f} % of a "
               f"1 Mbit/s CAN bus at the rate run ({a.rate or 'scenario'} Hz; from the "
               f"senders' counters: {bus['states_sent']} States, {bus['commands_sent']} "
               "Commands)")
        print("real time: report only (the rate this environment sustains; no acceptance gate)")
        return True, False, "report"
    period_us = 1e6 / rate
    # The floor itself moved: the minimal round trip's p99 before and after the run differ
    # by more than the latency gate's own margin, so the VM's load changed under the
    # attempt and its latency ratio compares two different machines.
    floor_drift = max(pp["p99_us"], after["p99_us"]) / max(1e-9, min(pp["p99_us"],
                                                                     after["p99_us"]))
    disturbed = (max(wake_p99_us) > DISTURBED_WAKE_P99_PERIODS * period_us or
                 floor_drift > FLOOR_DRIFT_LIMIT)
    summary = (f"plant wake p99 {', '.join(f'{w:.0f}' for w in wake_p99_us)} us (bound "
               f"{DISTURBED_WAKE_P99_PERIODS * period_us:.0f} us), round-trip p99 before/after "
               f"{pp['p99_us']:.0f}/{after['p99_us']:.0f} us ({floor_drift:.2f}x, bound "
               f"{FLOOR_DRIFT_LIMIT}x): host {'disturbed' if disturbed else 'quiet'}")
    return r.returncode == 0, disturbed, summary


def cmd_realtime(a):
    """Event-triggered real time against the same boot's minimal paced vcan round trip.
    With --z00 Z00_SCENARIO (the real-time acceptance): SP-SD with latency compensation on
    (--compensation; measured L), then Z00 in the same conditions; gates: saturated <= 0.1 %,
    RMS after 5 s <= 2x lockstep's, SP-SD's RMS <= 1/5 of Z00's, latency p50/p99 <= 1.3x the
    round trip's. Overruns: timing_vcan_overruns_within_1pct on --out.

    A retry (up to REALTIME_ATTEMPTS attempts in all) only when the gates failed on a host
    that disturbed the attempt: the plant's own timer wake p99 above a period (not the loop's
    doing), or the minimal round trip's p99 moving by more than 1.3x between before and after
    the run (the floor the latency is compared with changed under it). Every attempt is
    reported and kept; the last decides. A failure on a quiet host fails at once."""
    base = a.out or tempfile.mkdtemp(prefix="hil-realtime-")
    attempt = 1
    ok, disturbed, summary = realtime_attempt(a, base)
    report(f"real time: attempt {attempt}: gates {'held' if ok else 'FAILED'}; {summary}")
    while not ok and disturbed and attempt < REALTIME_ATTEMPTS:
        keep = base.rstrip("/") + f"_attempt{attempt}"
        shutil.rmtree(keep, ignore_errors=True)
        os.rename(base, keep)
        report(f"real time: attempt {attempt} kept in {keep}; a retry (the host was disturbed)")
        attempt += 1
        ok, disturbed, summary = realtime_attempt(a, base)
        report(f"real time: attempt {attempt}: gates {'held' if ok else 'FAILED'}; {summary}")
    check(ok, "real-time acceptance gates (realtime-report, above)")
    if not a.out:
        shutil.rmtree(base, ignore_errors=True)


def wait_for_plant_step(step, timeout_s=60.0):
    """Blocks until the plant's PlantStatus heartbeat reports `step`."""
    import socket
    import struct
    sock = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    sock.bind(("vcan0",))
    sock.settimeout(1.0)
    deadline = time.time() + timeout_s
    try:
        while time.time() < deadline:
            try:
                frame = sock.recv(16)
            except socket.timeout:
                continue
            can_id, dlc = struct.unpack_from("<IB", frame)
            if can_id == 0x100 and dlc == 8:  # PlantStatus, node 0
                if struct.unpack_from("<I", frame, 8 + 2)[0] >= step:
                    return
    finally:
        sock.close()
    fail(f"the plant never reported step {step} (PlantStatus) within {timeout_s} s")


def cmd_faults(a):
    """Live fault injection with cansend, and bad frames that must be ignored."""
    codec = load_codec()
    work = tempfile.mkdtemp(prefix="hil-faults-")
    out = os.path.join(work, "hil")

    fault_inject = codec.Dbc().message("FaultInject")

    def frame(delta, counter, corrupt_crc=False, dlc=4):
        can_id, data, _ = codec.encode(fault_inject, {"Mode": 1, "Delta": delta}, 0, counter)
        data = bytes([data[0] ^ (0x5A if corrupt_crc else 0)]) + data[1:]
        return codec.cansend_text(can_id, data[:dlc])

    fault_line = subprocess.run([tool("fault-frame"), "0.5", "--counter", "1"], check=True,
                                capture_output=True, text=True).stdout.strip()

    def during():
        # Inject at a known simulated time (2 s) rather than a wall time:
        # lockstep runs as fast as the bus allows.
        wait_for_plant_step(2000)
        bad = [
            frame(0.3, 1, corrupt_crc=True),        # wrong CRC
            frame(0.3, 1, dlc=3),                   # wrong length
            "7F0#0011223344556677",                 # unknown id
            "035#00",                               # FaultInject for node 5: not ours
        ]
        for b in bad:
            subprocess.run(["cansend", "vcan0", b], check=True)
        subprocess.run(["cansend", "vcan0", fault_line], check=True)   # Δ := 0.5
        subprocess.run(["cansend", "vcan0", frame(0.2, 1)], check=True)  # repeated counter
        # a State for the firmware with a wrong CRC: must be rejected there
        subprocess.run(["cansend", "vcan0", "010#0000000000000000"], check=True)

    prc, frc = run_pair(a.scenario, out, "lockstep", a.duration, during=during)
    check(prc == 0 and frc == 0, f"plant and firmware exit 0 (got {prc}, {frc})")
    log = read_rows(os.path.join(out, "log.csv"))
    deltas = sorted({round(float(r["delta"]), 4) for r in log})
    report(f"faults: delta values seen in the plant's log: {deltas}")
    check(0.5 in deltas, "cansend FaultInject (tools/fault-frame 0.5) changed delta to 0.5")
    check(0.3 not in deltas and 0.2 not in deltas,
          "bad-CRC, short and repeated-counter fault frames were not applied")
    first = next(float(r["t_s"]) for r in log if round(float(r["delta"]), 4) == 0.5)
    check(all(round(float(r["delta"]), 4) == 0.5 for r in log if float(r["t_s"]) > first + 0.01),
          f"override holds from t = {first:.3f} s to the end")
    check(first >= 2.0, "and not before the injection (plant step 2000)")
    bus = read_metrics(out)["timing"]["bus"]
    print(f"plant bus counters: {json.dumps(bus)}")
    check(bus["fault_frames_applied"] == 1, "exactly one fault frame applied")
    check(bus["fault_frames_rejected"] >= 2, "bad CRC and bad length fault frames counted")
    check(bus["unknown_ids"] >= 1, "unknown id counted")
    with open(os.path.join(out, "firmware.json")) as f:
        fw = json.load(f)
    check(fw["state_e2e"]["bad_crc"] >= 1, "firmware counted the bad-CRC State frame")
    check(fw["rejected_frames"] >= 1, "firmware reports rejected frames")
    shutil.rmtree(work, ignore_errors=True)


def cmd_record(a):
    """The bus record is complete or the run says it is not: candump stopped (SIGSTOP)
    for 4 s mid-run (longer than the 3 s after which `candump -T 3000` quits)
    resumes and drains, so the record is complete; candump killed mid-run leaves a cut
    record, which hil-report names with both counts (exit 1) and never turns into a
    load figure."""
    work = tempfile.mkdtemp(prefix="hil-record-")

    def stall(cap):
        time.sleep(2.0)
        cap.send_signal(signal.SIGSTOP)
        time.sleep(4.0)
        cap.send_signal(signal.SIGCONT)

    def kill(cap):
        time.sleep(2.0)
        cap.kill()

    for name, during, complete in (("stalled", stall, True), ("killed", kill, False)):
        out = os.path.join(work, name)
        prc, frc = run_pair(a.scenario, out, "lockstep", a.duration, candump=True,
                            during_candump=during)
        check(prc == 0 and frc == 0, f"{name}: plant and firmware exit 0 (got {prc}, {frc})")
        r = subprocess.run([tool("internal/hil-report"), out], capture_output=True, text=True)
        print(r.stdout + r.stderr)
        rec = read_metrics(out)["bus_record"]
        with open(os.path.join(out, "bus.json")) as f:
            bus = json.load(f)
        check("as recorded" not in r.stdout and "frames_per_s" not in bus,
              f"{name}: no load figure from the record")
        check(bus["states_sent"] == rec["states_sent"] and "counters" in bus["source"],
              f"{name}: load from the counters ({bus['load_at_1Mbit_percent_at_scenario_rate']:.1f} %)")
        if complete:
            check(r.returncode == 0 and rec["complete"],
                  f"{name}: record complete after a 4 s stall: {rec['states_in_record']} States "
                  f"of {rec['states_sent']}, {rec['commands_in_record']} Commands of "
                  f"{rec['commands_sent']}")
        else:
            check(r.returncode == 1 and not rec["complete"], f"{name}: hil-report exits 1 "
                  f"(got {r.returncode}), metrics.json bus_record.complete false")
            numbers = (f"holds {rec['states_in_record']} State frames, the plant sent "
                       f"{rec['states_sent']}")
            check(rec["states_in_record"] < rec["states_sent"] and numbers in r.stderr,
                  f"{name}: the error names both numbers ({numbers})")
    shutil.rmtree(work, ignore_errors=True)


def main():
    global ARGS
    p = support.parser(bin_dir=True)
    sub = p.add_subparsers(dest="cmd", required=True)
    for name in ("lockstep", "realtime", "faults", "record"):
        s = sub.add_parser(name)
        s.add_argument("scenario")
        s.add_argument("duration", type=float)
        s.add_argument("--candump", action="store_true")
        s.add_argument("--scalar", default="double", choices=("double", "float", "fixed"))
        s.add_argument("--rate", type=float, default=None)
        s.add_argument("--no-overrun-safe-state", action="store_true",
                       help="realtime: firmware keeps controlling through overruns")
        s.add_argument("--report", action="store_true",
                       help="realtime: record the bus and report; no acceptance gate")
        s.add_argument("--z00", help="realtime: the Z00 scenario of the acceptance comparison")
        s.add_argument("--out", help="realtime: keep the runs in this directory")
        s.add_argument("--compensation", choices=("on", "off", "auto"), default="on",
                       help="realtime --z00: latency compensation (measured L) on, off, or on "
                       "only when the round trip's p99 is above the design check's edge")
    ARGS = p.parse_args()
    support.set_report(report)
    {"lockstep": cmd_lockstep, "realtime": cmd_realtime, "faults": cmd_faults,
     "record": cmd_record}[ARGS.cmd](ARGS)


if __name__ == "__main__":
    main()
