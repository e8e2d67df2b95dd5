#!/usr/bin/python3
"""Crash-safe records on vcan0 (CTest label `vcan`; docs/records.md).

  kill MODE       for each victim (hil-plant, hil-firmware): kill -9 mid-run; the
                  victim's record (log.csv.part / firmware.csv.part) holds every period
                  up to <= 100 ms before the kill as complete CSV rows, and
                  tools/internal/hil-report recomputes the metrics and says the run was cut
  signal MODE     SIGTERM to hil-firmware and SIGINT to hil-plant mid-run: each exits
                  130 with complete outputs under their final names (no .part left)

MODE: lockstep or realtime. "The periods the victim had run when it was killed" come
from the survivor's record: in lockstep neither side runs a period the other did not
answer; in real time the firmware steps only on States and the plant's command stops
changing when the firmware dies.

  records_test.py --bin BIN --root SRC {kill|signal} {lockstep|realtime} SCENARIO
Exit: 0 pass, 1 fail (message says what).
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from support import check, fail, parser  # noqa: E402

A = None
MAX_LOST_S = 0.100  # rows at risk when a process dies


def start(out, mode, duration=30, fw_extra=()):
    rt = ["--rt"] if mode == "realtime" else []
    # Real time under User-Mode Linux overruns often: the overrun safe state would stop
    # the controller stepping (and its record growing); this test is about the records.
    fw_extra = list(fw_extra) + (["--no-overrun-safe-state"] if mode == "realtime" else [])
    fw = subprocess.Popen([os.path.join(A.bin, "hil-firmware"), A.scenario, "--iface", "vcan0",
                           f"--{mode}", "--out", out, "--quiet", "--peer-timeout", "5"] + rt +
                          list(fw_extra))
    plant = subprocess.Popen([os.path.join(A.bin, "hil-plant"), A.scenario, "--iface", "vcan0",
                              f"--{mode}", "--out", out, "--duration", str(duration), "--quiet",
                              "--peer-timeout", "5"] + rt)
    return fw, plant


def rows_of(path):
    """(complete data rows, the bytes after the last newline).
    A kill -9 can land inside the writer's write(): the kernel stops a write to a file
    between two pages, so the file may end in the first part of one row. No writer can
    prevent that; readers (hil-report) drop what follows the last newline."""
    with open(path, "rb") as f:
        data = f.read()
    cut = data.rfind(b"\n") + 1
    lines = data[:cut].decode().splitlines()
    return [line.split(",") for line in lines[1:]], data[cut:]


def wait_for_rows(path, n, timeout=60):
    """Waits until PATH holds at least n rows; returns the wall time it took."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if os.path.exists(path):
            with open(path, "rb") as f:
                if f.read().count(b"\n") > n:
                    return time.monotonic() - t0
        time.sleep(0.05)
    fail(f"{path}: fewer than {n} rows after {timeout} s")


def end(p, timeout=30):
    try:
        return p.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        return p.wait()


def kill_case(victim, mode):
    out = tempfile.mkdtemp(prefix=f"records_{victim}_{mode}_")
    fw, plant = start(out, mode)
    target = plant if victim == "plant" else fw
    part = os.path.join(out, "log.csv.part" if victim == "plant" else "firmware.csv.part")
    # Let the loop run ~2000 periods first, then kill; the wall rate of periods is
    # measured from the record's growth over the last second before the kill.
    # The wall rate of lockstep periods: the survivor's record's growth over the 2 s
    # before the kill (its own writer lags by the same <= 50 ms at both ends).
    other = os.path.join(out, "firmware.csv.part" if victim == "plant" else "log.csv.part")
    wait_for_rows(part, 1000 if mode == "lockstep" else 100)
    wait_for_rows(other, 100)
    t0 = time.monotonic()
    with open(other, "rb") as f:
        before = f.read().count(b"\n")
    time.sleep(2.0)
    with open(other, "rb") as f:
        after = f.read().count(b"\n")
    wall_rate = max(after - before, 1) / (time.monotonic() - t0)  # periods per wall second
    kill_ns = time.monotonic_ns()  # CLOCK_MONOTONIC, the clock of firmware.json's times
    target.send_signal(signal.SIGKILL)
    end(target)
    survivor_rc = end(fw if victim == "plant" else plant)
    rows, torn = rows_of(part)
    # Complete rows, then at most the first part of one row (a write torn at a page
    # boundary by the kill), which never reaches a final file.
    check(len(torn) < 1024,
          f"{victim} killed ({mode}): {os.path.basename(part)} holds complete rows, then "
          f"{len(torn)} bytes of one row cut by the kill")
    widths = {len(r) for r in rows}
    check(len(widths) == 1, f"{victim} killed ({mode}): every row has the same {widths} columns")
    check(not os.path.exists(os.path.join(out, "metrics.json" if victim == "plant"
                                          else "firmware.json")),
          f"{victim} killed ({mode}): no final file written by the victim")
    # Periods are counted in plant periods (1 kHz): `ran` is the last one the victim had
    # run at the kill, `got` the last one its record holds.
    if victim == "plant":
        steps = [round(float(r[0]) * 1000) for r in rows]
        got = steps[-1]
        if mode == "lockstep":  # the firmware stepped on every State the plant sent
            fw_rows, _ = rows_of(os.path.join(out, "firmware.csv"))
            ran = int(fw_rows[-1][0])
        else:  # the plant's clock: periods since the firmware's first planned wake
            with open(os.path.join(out, "firmware.json")) as f:
                timing = json.load(f)["timing"]
            # the timer's first planned wake, or the event trigger's sample-window origin
            first_ns = timing.get("first_planned_wake_ns", timing.get("sample_grid_origin_ns"))
            ran = int((kill_ns - first_ns) / 1e6)
    else:
        steps = [int(r[0]) for r in rows]
        got = steps[-1]
        plant_rows, _ = rows_of(os.path.join(out, "log.csv"))
        if mode == "lockstep":
            ran = len(plant_rows) - 1
        else:
            # Real time: the firmware numbers its own periods, so count steps instead:
            # each step sent one Command; the plant's rows with a measured latency are the
            # Commands it applied. Lost steps become plant periods at the run's mean
            # spacing of applied Commands.
            fresh = [i for i, r in enumerate(plant_rows) if r[13] != ""]
            spacing = (fresh[-1] + 1) / len(fresh)
            ran = round(len(fresh) * spacing)
            steps_lost = len(fresh) - len(rows)
            got = ran - round(max(steps_lost, 0) * spacing)
    if mode == "lockstep":
        check(steps == list(range(steps[0], steps[0] + len(steps))),
              f"{victim} killed ({mode}): the rows are consecutive periods (no gap)")
    else:  # real time skips overrun periods (the firmware steps only on fresh States);
        # event-triggered, a State delayed into the next sample window takes that window's
        # index and the next State repeats it (docs/timing.md): never decreasing.
        check(all(b >= a for a, b in zip(steps, steps[1:])) and steps[-1] > steps[0],
              f"{victim} killed ({mode}): the rows' periods never decrease")
    rate = wall_rate if mode == "lockstep" else 1000.0
    lost_s = max(ran - got, 0) / rate
    print(f"figure: {victim} killed ({mode}): record ends at period {got}, the victim had run "
          f"{ran}; {ran - got} lost = {lost_s * 1e3:.1f} ms at {rate:.0f} periods/s; survivor "
          f"exit {survivor_rc}", flush=True)
    check(lost_s <= MAX_LOST_S, f"{victim} killed ({mode}): at most {MAX_LOST_S * 1e3:.0f} ms "
          f"of periods lost ({lost_s * 1e3:.1f} ms)")
    got = len(rows)
    if victim == "plant":
        r = subprocess.run([os.path.join(A.root, "tools", "internal", "hil-report"), out],
                           capture_output=True, text=True)
        check(r.returncode == 5 and "the run was cut" in r.stderr,
              f"hil-report on the cut run exits 5 and says it was cut (rc {r.returncode}: "
              f"{r.stderr.strip()[-200:]})")
        with open(os.path.join(out, "metrics.json")) as f:
            m = json.load(f)
        check(m["run_status"] == "cut" and m["log_rows"] == got and m["rms_error_rad"] > 0,
              f"metrics recomputed from the {got} rows (RMS {m['rms_error_rad']:.3e} rad)")


def signal_case(mode):
    out = tempfile.mkdtemp(prefix=f"records_signal_{mode}_")
    fw, plant = start(out, mode)
    wait_for_rows(os.path.join(out, "firmware.csv.part"), 500)
    fw.send_signal(signal.SIGTERM)
    fw_rc = end(fw)
    plant.send_signal(signal.SIGINT)
    plant_rc = end(plant)
    check(fw_rc == 130, f"hil-firmware exits 130 on SIGTERM ({mode}; got {fw_rc})")
    check(plant_rc == 130, f"hil-plant exits 130 on SIGINT ({mode}; got {plant_rc})")
    for name in ("firmware.csv", "firmware.json", "log.csv", "metrics.json"):
        check(os.path.exists(os.path.join(out, name)), f"{name} complete under its final name")
    left = [n for n in os.listdir(out) if n.endswith((".part", ".tmp"))]
    check(not left, f"no .part/.tmp left ({left})")
    rows, torn = rows_of(os.path.join(out, "firmware.csv"))
    with open(os.path.join(out, "firmware.json")) as f:
        fj = json.load(f)
    check(not torn and len(rows) == fj["log_rows"] and fj["run_status"] == "interrupted",
          f"firmware.csv holds the {len(rows)} rows firmware.json counts; run_status interrupted")
    with open(os.path.join(out, "metrics.json")) as f:
        m = json.load(f)
    rows, torn = rows_of(os.path.join(out, "log.csv"))
    check(not torn and len(rows) == m["log_rows"] and m["run_status"] == "interrupted",
          f"log.csv holds the {len(rows)} rows metrics.json counts; run_status interrupted")


def main():
    global A
    p = parser(bin_dir=True)
    p.add_argument("cmd", choices=["kill", "signal"])
    p.add_argument("mode", choices=["lockstep", "realtime"])
    p.add_argument("scenario")
    A = p.parse_args()
    if A.cmd == "kill":
        kill_case("plant", A.mode)
        kill_case("firmware", A.mode)
    else:
        signal_case(A.mode)
    return 0


if __name__ == "__main__":
    sys.exit(main())
