#!/usr/bin/python3
"""The robustness maps reproduce the known points, from real hil-sweep runs:

1. Example 2 SP-SD, latency x rate (no compensation): at 1 kHz certified (never saturated,
   RMS after 5 s < 0.01 rad) at 0.6 ms and not at 0.7 ms (the sampled-data edge near
   0.7 ms, docs/timing.md); at 2 kHz certified at both; the design checker's sampling
   check predicts exactly the certified cells here.
2. Example 2, lowest Δ x inertia ratio, SP-SD and Z00: the paper's point (Δ min 0.5,
   inertia 1) is certified for SP-SD, and Z00 saturates there (the paper's claim).
3. Bad input: --x not an axis, a missing table -> exit 2 naming the file.

  maps_test.py HIL_SWEEP SOURCE_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "hil"))
import support  # noqa: E402

TALLY = support.Tally()
check, failures = TALLY.check, TALLY.failures


def spec(base, controllers, *axes):
    """A sweep spec's text: base (TOML value), controllers, (name, values) axes."""
    text = f"base = {base}\ncontrollers = {json.dumps(controllers)}\n"
    for name, values in axes:
        text += f'[[axis]]\nname = "{name}"\nvalues = {json.dumps(values)}\n'
    return text


def sweep(hil_sweep, spec_text, work, name):
    spec = os.path.join(work, name + ".toml")
    with open(spec, "w") as f:
        f.write(spec_text)
    out = os.path.join(work, name)
    subprocess.run([hil_sweep, spec, "--out", out, "--workers", "2", "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)
    return out


def maps(plot, out, *extra):
    return subprocess.run([plot, "--maps", out, *extra], capture_output=True, text=True)


def main():
    hil_sweep, root = (os.path.abspath(p) for p in sys.argv[1:3])
    plot = os.path.join(root, "tools", "plot")
    paper = os.path.join(root, "scenarios", "paper")
    work = tempfile.mkdtemp(prefix="hil-maps-")

    lat = sweep(hil_sweep, spec(f'"{paper}/example2_spsd.toml"', ["spsd"],
                                ("command_latency_s", [0.0006, 0.0007]),
                                ("control_rate_hz", [1000.0, 2000.0])), work, "latency")
    r = maps(plot, lat)
    check(r.returncode == 0, f"tools/plot --maps writes the latency maps (rc {r.returncode}) {r.stderr}")
    for png in ("maps_rms.png", "maps_saturated.png", "maps_peak_tau.png", "maps_diverged.png"):
        check(os.path.getsize(os.path.join(lat, png)) > 10000, f"{png} written")
    with open(os.path.join(lat, "maps.json")) as f:
        m = json.load(f)["controllers"]["spsd"]
    cert = {(float(x), float(y)) for x, y in m["certified"]}
    check((0.0006, 1000.0) in cert, "1 kHz, 0.6 ms: certified")
    check((0.0007, 1000.0) not in cert, "1 kHz, 0.7 ms: past the sampled-data edge")
    check({(0.0006, 2000.0), (0.0007, 2000.0)} <= cert, "2 kHz: certified at 0.6 and 0.7 ms")
    check(m["sampling_ok_not_certified"] == 0 and m["certified_not_sampling_ok"] == 0,
          f"the design check's sampling prediction is the certified region here ({m})")

    di = sweep(hil_sweep, spec(f'{{ spsd = "{paper}/example2_spsd.toml", '
                               f'z00 = "{paper}/example2_z00.toml" }}', ["spsd", "z00"],
                               ("delta_min", [0.5, 1.0]), ("inertia_ratio", [1.0, 2.0])),
               work, "delta")
    r = maps(plot, di, "--x", "delta_min", "--y", "inertia_ratio")
    check(r.returncode == 0, f"tools/plot --maps writes the Δ x inertia maps (rc {r.returncode})")
    with open(os.path.join(di, "maps.json")) as f:
        c = json.load(f)["controllers"]
    paper_point = (0.5, 1.0)
    check(paper_point in {(float(x), float(y)) for x, y in c["spsd"]["certified"]},
          "SP-SD is certified at the paper's point (Δ min 0.5, inertia ratio 1)")
    check(paper_point in {(float(x), float(y)) for x, y in c["z00"]["saturated"]},
          "Z00 saturates at the paper's point")
    check(paper_point not in {(float(x), float(y)) for x, y in c["z00"]["certified"]},
          "so Z00 is not certified there")

    r = maps(plot, di, "--x", "delta_min", "--y", "no_such_axis")
    check(r.returncode == 2 and "no_such_axis" in r.stderr and "sweep.csv" in r.stderr,
          f"an unknown axis: exit 2 naming it and the table ({r.returncode}: {r.stderr.strip()})")
    r = maps(plot, os.path.join(work, "missing"))
    check(r.returncode == 2 and "file not found" in r.stderr,
          f"a missing table: exit 2 ({r.returncode}: {r.stderr.strip()})")
    if failures:
        print(f"{len(failures)} failures; work dir {work}")
        return 1
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
