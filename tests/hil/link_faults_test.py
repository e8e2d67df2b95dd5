#!/usr/bin/python3
"""Link faults, supervision and floods over vcan0 (CTest label `vcan`).

  loss SCENARIO CLEAN DURATION   seeded frame loss ([fault.bus] of SCENARIO):
                                 hil-sim repeats exactly, never saturates, RMS
                                 x̄ after 5 s <= 3x CLEAN's; lockstep over vcan0
                                 bit-identical to hil-sim with the same stage
  kill SCENARIO DURATION         kill -9 of hil-firmware mid-run (lockstep, then
                                 real time): the plant's tau = 0 within N
                                 periods of the last good Command, from its log
  outage SCENARIO DURATION       real time, a 100 ms total outage of the link:
                                 plant and firmware safe states within their N
                                 periods, recovery afterwards, in the logs
  flood SCENARIO DURATION        random frames at full rate on unrelated ids
                                 (bit-identical), on the protocol's own ids
                                 (bit-identical or an E2E stop, never a silent
                                 divergence), forged RunControl stops (ignored)
Exit: 0 pass, 1 fail, 77 skip.
"""
import json
import os
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hil_test as H  # noqa: E402  (report, check, binary, run_pair, ...)

check, report, binary = H.check, H.report, H.binary


def sim(scenario, out, duration):
    subprocess.run([binary("hil-sim"), scenario, "--out", out, "--duration", str(duration),
                    "--quiet"], check=True, stdout=subprocess.DEVNULL)
    return H.read_metrics(out)


def log_bytes(d):
    with open(os.path.join(d, "log.csv"), "rb") as f:
        return f.read()


def show_first_difference(a, b):
    for i, (x, y) in enumerate(zip(log_bytes(a).splitlines(), log_bytes(b).splitlines())):
        if x != y:
            print(f"first difference at line {i + 1}:\n  sim: {x[:200]}\n  hil: {y[:200]}")
            return


def derive(scenario, work, name, replace):
    """A copy of SCENARIO with [fault.bus] keys replaced ({key: value})."""
    with open(scenario) as f:
        text = f.read()
    for key, value in replace.items():
        text, n = re.subn(rf"^{key} = [^\n#]*", f"{key} = {value}", text, flags=re.M)
        if n != 1:
            H.fail(f"{scenario}: no single '{key} = ' line to replace")
    path = os.path.join(work, name + ".toml")
    with open(path, "w") as f:
        f.write(text)
    return path


def start_pair(scenario, out, mode, duration, plant_extra=()):
    os.makedirs(out, exist_ok=True)
    rt = ["--rt"] if mode == "realtime" else []
    fw = subprocess.Popen([binary("hil-firmware"), scenario, "--iface", "vcan0", f"--{mode}",
                           "--out", out, "--quiet"] + rt)
    plant = subprocess.Popen([binary("hil-plant"), scenario, "--iface", "vcan0", f"--{mode}",
                              "--out", out, "--duration", str(duration), "--quiet"] + rt +
                             list(plant_extra))
    return fw, plant


def wait(p, timeout=3600):
    try:
        return p.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        return p.wait()


# ---------------------------------------------------------------------------

def cmd_loss(a):
    work = tempfile.mkdtemp(prefix="hil-loss-")
    s1, s2, clean = (os.path.join(work, n) for n in ("sim1", "sim2", "clean"))
    t0 = time.time()
    m1 = sim(a.scenario, s1, a.duration)
    sim(a.scenario, s2, a.duration)
    mc = sim(a.clean, clean, a.duration)
    check(log_bytes(s1) == log_bytes(s2), "hil-sim with the seeded stage repeats exactly")
    ratio = m1["rms_error_after_5s_rad"] / mc["rms_error_after_5s_rad"]
    report(f"loss: RMS after 5 s {m1['rms_error_after_5s_rad']:.4e} rad vs fault-free "
           f"{mc['rms_error_after_5s_rad']:.4e} rad ({ratio:.2f}x), saturated "
           f"{m1['saturated_fraction']}, hil-sim {time.time() - t0:.1f} s for 3 runs")
    check(ratio <= 3.0, f"RMS x_err after 5 s within 3x the fault-free figure ({ratio:.2f}x)")
    check(m1["saturated_fraction"] == 0, "never saturates")
    rows = H.read_rows(os.path.join(s1, "log.csv"))
    safe = sum(int(r["plant_safe"]) for r in rows)
    report(f"loss: {safe} of {len(rows)} periods under the plant's safe reaction")
    hil = os.path.join(work, "hil")
    t0 = time.time()
    prc, frc = H.run_pair(a.scenario, hil, "lockstep", a.duration)
    wall = time.time() - t0
    check(prc == 0 and frc == 0, f"lockstep with faults: plant and firmware exit 0 ({prc}, {frc})")
    H.hil_report(hil)  # merges the firmware's estimates into log.csv, checks the record
    same = log_bytes(hil) == log_bytes(s1)
    show_first_difference(s1, hil)
    check(same, "lockstep over vcan0 with the seeded stage is bit-identical to hil-sim's")
    m = H.read_metrics(hil)
    e2e = m["timing"]["e2e_commands"]
    with open(os.path.join(hil, "firmware.json")) as f:
        fw = json.load(f)
    report(f"loss: lockstep {a.duration} s in {wall:.1f} s wall, no re-send waits "
           f"(states_resent {m['timing']['bus']['states_resent']}); plant Command E2E "
           f"{json.dumps(e2e)}; firmware State E2E {json.dumps(fw['state_e2e'])}")
    resent, lost = m["timing"]["bus"]["states_resent"], e2e["states_lost_by_fault_stage"]
    # A re-send is a 100 ms wait; lost frames must cost none (a slow start, or a firmware
    # starved > 100 ms by a loaded host, may still cost a few).
    check(resent * 20 < lost, f"lost frames cost no re-send timeout ({resent} re-sends, "
          f"{lost} States and {e2e['lost_frames']} Commands lost)")
    check(e2e["states_lost_by_fault_stage"] > 0 and e2e["ok_some_lost"] > 0,
          "the stage lost States and Commands, and both ends counted it")

    # Reordering and a NaN sensor (20 ms at t = 3 s), no loss: lockstep over
    # vcan0 bit-identical to hil-sim, the firmware never stepped on the
    # NotAvailable readings (it counted each), Commands held back were stale.
    other = derive(a.scenario, work, "reorder_nan", {"loss_share": "0.0", "reorder_share": "0.1"})
    with open(other) as f:
        text = f.read()
    text = re.sub(r"^# \[fault\.sensor\]", "[fault.sensor]", text, flags=re.M)
    text = re.sub(r"^# (nan_from_s = )[^\n#]*", r"\g<1>3.0 ", text, flags=re.M)
    text = re.sub(r"^# (nan_s = )[^\n#]*", r"\g<1>0.02 ", text, flags=re.M)
    with open(other, "w") as f:
        f.write(text)
    s3, hil2 = os.path.join(work, "sim3"), os.path.join(work, "hil2")
    sim(other, s3, a.duration)
    prc, frc = H.run_pair(other, hil2, "lockstep", a.duration)
    check(prc == 0 and frc == 0, f"lockstep, reordered + NaN sensor: exits 0 ({prc}, {frc})")
    H.hil_report(hil2)
    show_first_difference(s3, hil2)
    check(log_bytes(hil2) == log_bytes(s3),
          "lockstep over vcan0 with reordering and a NaN sensor is bit-identical to hil-sim's")
    with open(os.path.join(hil2, "firmware.json")) as f:
        fw2 = json.load(f)
    e2e2 = H.read_metrics(hil2)["timing"]["e2e_commands"]
    report(f"reorder+nan: firmware readings_unavailable {fw2['readings_unavailable']}, State E2E "
           f"{json.dumps(fw2['state_e2e'])}; plant unbound (stale) Commands {e2e2['unbound']}")
    check(fw2["readings_unavailable"] == 20, "the firmware counted the 20 NotAvailable readings "
          f"({fw2['readings_unavailable']})")
    check(fw2["state_e2e"]["wrong_sequence"] > 0 and e2e2["unbound"] > 0,
          "reordered States were refused as old, held-back Commands as answering no State")
    shutil.rmtree(work, ignore_errors=True)


def check_plant_safe_after_kill(out, n, what):
    """From the plant's log: the periods after the last good Command (metrics.json
    timing.supervision.last_command_step) reach tau = 0 within n periods, and stay there."""
    m = H.read_metrics(out)
    sup = m["timing"]["supervision"]
    last = sup["last_command_step"]
    rows = H.read_rows(os.path.join(out, "log.csv"))
    after = [r for r in rows if round(float(r["t_s"]) * 1000) > last]
    safe = [i for i, r in enumerate(after) if int(r["plant_safe"]) == 1]
    check(safe, f"{what}: the plant entered its safe reaction after the kill ({json.dumps(sup)})")
    first = round(float(after[safe[0]]["t_s"]) * 1000)
    check(0 < first - last <= n,
          f"{what}: safe reaction {first - last} periods after the last good Command (N = {n})")
    tail = after[safe[0]:]
    check(all(int(r["plant_safe"]) == 1 and float(r["tau_Nm"]) == 0.0 for r in tail),
          f"{what}: tau = 0 and plant_safe = 1 in all {len(tail)} logged periods from then on")
    report(f"kill: {what}: last good Command in period {last}, tau = 0 from period {first} "
           f"({first - last} periods, N = {n}), {len(tail)} periods in the safe state")


def cmd_kill(a):
    work = tempfile.mkdtemp(prefix="hil-kill-")
    n = 3  # the scenario's [supervision] timeout_periods
    scen = derive(a.scenario, work, "noloss", {"loss_share": "0.0"})
    for mode in ("lockstep", "realtime"):
        out = os.path.join(work, mode)
        fw, plant = start_pair(scen, out, mode, a.duration, ["--peer-timeout", "1"])
        H.wait_for_plant_step(2000)
        os.kill(fw.pid, signal.SIGKILL)
        fw.wait()
        prc = wait(plant, 120)
        check(prc == 4, f"{mode}: plant exits 4 (peer timeout) after the firmware's kill -9 ({prc})")
        check_plant_safe_after_kill(out, n, mode)
    shutil.rmtree(work, ignore_errors=True)


def cmd_outage(a):
    work = tempfile.mkdtemp(prefix="hil-outage-")
    scen = derive(a.scenario, work, "outage", {"loss_share": "0.0", "outage_start_s": "3.0",
                                                "outage_s": "0.1"})
    out = os.path.join(work, "rt")
    prc, frc = H.run_pair(scen, out, "realtime", a.duration)
    check(prc == 0 and frc == 0, f"real time with a 100 ms outage: both exit 0 ({prc}, {frc})")
    rows = H.read_rows(os.path.join(out, "log.csv"))
    n = 3
    t = [float(r["t_s"]) for r in rows]
    safe = [int(r["plant_safe"]) == 1 for r in rows]
    # Safe periods outside the outage (start-up, a host that starves a process) are
    # reported, not gated: the outage is.
    outside = sum(1 for ti, si in zip(t, safe) if si and not 2.99 <= ti <= 3.2)
    in_outage = [ti for ti, si in zip(t, safe) if si and 3.0 <= ti < 3.1]
    check(in_outage, "the plant's safe reaction shows in its log during the outage")
    first = min(in_outage)
    check(first <= 3.0 + (n + 1) * 1e-3,
          f"plant safe within N = {n} periods of the outage's start (from t = {first:.3f} s)")
    check(all(safe[i] for i, ti in enumerate(t) if first <= ti < 3.1),
          "and safe through the rest of the outage")
    back = [ti for ti, si in zip(t, safe) if not si and ti >= 3.1]
    check(back and back[0] <= 3.1 + 0.05,
          f"plant recovered after the outage (first fresh period t = {back[0] if back else -1:.3f} s)")
    recovered = back[0]
    with open(os.path.join(out, "firmware.json")) as f:
        fw = json.load(f)
    check(fw["safe_entries"] >= 1 and fw["safe_exits"] >= 1,
          f"firmware entered its safe state and left it (entries {fw['safe_entries']}, "
          f"exits {fw['safe_exits']}, stale periods {fw['stale_periods']})")
    report(f"outage: plant safe from {first:.3f} s, fresh Commands again at {recovered:.3f} s, for "
           f"an outage 3.000..3.100 s ({outside} safe periods elsewhere); firmware "
           f"safe entries {fw['safe_entries']}, exits {fw['safe_exits']}, stale periods "
           f"{fw['stale_periods']}; no_new_data {fw['state_e2e']['no_new_data']}")
    shutil.rmtree(work, ignore_errors=True)


# The flood's pace: FLOOD_BURST frames every FLOOD_GAP_MS at most (8 k
# frames/s), what a real 1 Mbit/s CAN bus carries (an 8-byte standard frame
# is ~111-135 bits with stuffing: 7.4-9 k frames/s). cangen -g 0 (no gap)
# floods faster than any CAN bus and starves User-Mode Linux's one CPU: the
# 10 s lockstep run did not end within 9 minutes. Under UML a 1 ms sleep
# takes longer, so the rate reached is lower: the test reports it.
FLOOD_GAP_MS = 1
FLOOD_BURST = 8


def flood(ids, extra=()):
    """One paced cangen per id (random 8-byte data); returns them (kill when done)."""
    return [subprocess.Popen(["cangen", "vcan0", "-g", str(FLOOD_GAP_MS), "-c", str(FLOOD_BURST),
                              "-I", i, "-L", "8", "-D", "r"] + list(extra),
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            for i in ids]


def stop_all(procs):
    for p in procs:
        p.kill()
        p.wait()


def cmd_flood(a):
    work = tempfile.mkdtemp(prefix="hil-flood-")
    ref = os.path.join(work, "sim")
    sim(a.scenario, ref, a.duration)
    ref_log = log_bytes(ref)
    ref_rows = ref_log.splitlines()

    # 1. unrelated ids: an unknown message id at full rate (one cangen: four of them
    # starved a loaded UML host for more than 20 minutes)
    out = os.path.join(work, "unrelated")
    gens = []
    t0 = time.monotonic()
    prc, frc = H.run_pair(a.scenario, out, "lockstep", a.duration,
                          during=lambda: gens.extend(flood(["555"])))
    wall_s = time.monotonic() - t0
    stop_all(gens)
    check(prc == 0 and frc == 0, f"unrelated flood: both exit 0 ({prc}, {frc})")
    H.hil_report(out)
    show_first_difference(ref, out)
    check(log_bytes(out) == ref_log, "unrelated flood: log bit-identical to hil-sim's")
    bus = H.read_metrics(out)['timing']['bus']
    seen = bus['unknown_ids'] + bus['frames_other']  # 0x555: no message of the protocol
    check(seen > 0, f"unrelated flood: the plant saw the flood ({seen} frames)")
    report(f"flood: unrelated ids: bit-identical; plant saw {seen} flood frames in {wall_s:.1f} s "
           f"({seen / wall_s:.0f} frames/s, cangen -g {FLOOD_GAP_MS} -c {FLOOD_BURST})")

    # 2. the protocol's own ids (State, Command, RunControl of node 0)
    for ids in (["010"], ["020"], ["040"]):
        out = os.path.join(work, "own" + ids[0])
        gens = []
        t0 = time.monotonic()
        prc, frc = H.run_pair(a.scenario, out, "lockstep", a.duration,
                              during=lambda: gens.extend(flood(ids)),
                              plant_extra=["--peer-timeout", "2"],
                              fw_extra=["--peer-timeout", "2"])
        wall_s = time.monotonic() - t0
        stop_all(gens)
        subprocess.run([H.tool("internal/hil-report"), out], stdout=subprocess.DEVNULL)
        show_first_difference(ref, out)
        log = log_bytes(out)
        fw_path = os.path.join(out, "firmware.json")
        if not (os.path.exists(fw_path) and os.path.exists(os.path.join(out, "metrics.json"))):
            check(False, f"flood on {ids[0]}: both ends wrote their records (plant {prc}, "
                  f"firmware {frc}: one gave up before the run)")
            continue
        m = H.read_metrics(out)
        e2e = m["timing"]["e2e_commands"]
        with open(fw_path) as f:
            fw = json.load(f)
        counts = (f"{wall_s:.1f} s wall; plant Command E2E {json.dumps(e2e)}; firmware State E2E "
                  f"{json.dumps(fw['state_e2e'])}, conflicts {fw['state_conflicts']}, RunControl "
                  f"unbound {fw['run_control_unbound']}, refused before the start "
                  f"{fw['run_control_refused_before_start']}")
        # Every period up to the last Command the plant applied equals hil-sim's (after
        # an E2E stop the plant's own periods follow: its supervision, not the loop).
        last = m["timing"]["supervision"]["last_command_step"]
        rows = log.splitlines()[:last + 2]
        prefix_ok = rows == ref_rows[:len(rows)]
        check(prefix_ok, f"flood on {ids[0]}: every period up to the last applied Command "
              f"equals hil-sim's ({len(rows) - 1} periods): no silent divergence")
        if prc == 0 and frc == 0:
            check(log == ref_log, f"flood on {ids[0]}: run complete and bit-identical")
            report(f"flood: id {ids[0]}: bit-identical; {counts}")
        else:
            check(prc != 0 or frc != 0, "stopped")
            check(frc == 4 or prc == 4, f"flood on {ids[0]}: stopped with an E2E error ({prc}, {frc})")
            report(f"flood: id {ids[0]}: stopped with an E2E error after {len(rows) - 1} periods "
                   f"(plant {prc}, firmware {frc}); {counts}")
        check(m["timing"]["bus"]["commands_applied"] <= len(rows) - 1 + 1,
              "no more Commands applied than periods")

    # 3. forged RunControl stops with every counter (valid CRC, wrong nonce)
    codec = H.load_codec()
    rc_msg = codec.Dbc().message("RunControl")
    forged = []
    for c in range(16):
        can_id, data, _ = codec.encode(rc_msg, {"RunCommand": 3, "PeriodNs": 1000000,
                                                "RunNonce": 0x1234}, 0, c)
        forged.append(struct.pack("=IB3x8s", can_id, len(data), bytes(data).ljust(8, b"\0")))

    def send_forged():
        # All 16 from one raw socket, at once: one cansend process per frame
        # took seconds under UML, and the run could end before the last.
        H.wait_for_plant_step(2000)
        with socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW) as sock:
            sock.bind(("vcan0",))
            for f in forged:
                sock.send(f)

    out = os.path.join(work, "forged_stop")
    prc, frc = H.run_pair(a.scenario, out, "lockstep", a.duration, during=send_forged)
    check(prc == 0 and frc == 0, f"forged stops: both exit 0 ({prc}, {frc})")
    H.hil_report(out)
    check(log_bytes(out) == ref_log, "forged stops: the run went on to its end, bit-identical")
    with open(os.path.join(out, "firmware.json")) as f:
        fw = json.load(f)
    check(fw["run_control_unbound"] >= 16 - 1,
          f"forged stops counted as unbound ({fw['run_control_unbound']})")
    report(f"flood: 16 forged RunControl stops ignored (unbound {fw['run_control_unbound']}), "
           f"run complete")
    shutil.rmtree(work, ignore_errors=True)


def main():
    p = H.support.parser(bin_dir=True)
    sub = p.add_subparsers(dest="cmd", required=True)
    for name in ("loss", "kill", "outage", "flood"):
        s = sub.add_parser(name)
        s.add_argument("scenario")
        if name == "loss":
            s.add_argument("clean")
        s.add_argument("duration", type=float)
    a = p.parse_args()
    H.ARGS = a
    H.support.set_report(report)
    {"loss": cmd_loss, "kill": cmd_kill, "outage": cmd_outage, "flood": cmd_flood}[a.cmd](a)


if __name__ == "__main__":
    main()
