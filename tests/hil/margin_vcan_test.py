#!/usr/bin/python3
"""Real time states its margin (label vcan): Example 2 in real time with an injected latency
past the design check's edge (tools/run-hil --realtime --latency S, each Command held S on
the plant), once without latency compensation and once with it.

- The edge is read from hil-sim --check --json (max_latency_s) and the hold must lie
  comfortably past it.
- SP-SD without compensation (scenarios/paper/example2_spsd.toml): the margin expected before
  the run and the one measured after it are "outside", the saturated share is printed, the
  compensated alternative is named, and the run does not exit 0 (exit 6: a claim failed).
- SP-SD with compensation (scenarios/variants/example2_spsd_compensated.toml; the firmware is
  told the hold, --extra-latency): inside its margin at p50; exit 0 when every claim held,
  else exit 6 naming the one that failed. Up to 3 attempts, a retry only when a claim failed
  on a host that starved the VM (the plant's own timer wake p99 above a period).

  margin_vcan_test.py --root SOURCE_DIR --bin BIN_DIR [--latency S] [--duration S]
"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from support import check, parser  # noqa: E402

CLAIM_FAILED = 6
ATTEMPTS = 3  # compensated runs at most: a retry only when a claim failed on a starved host


def run(a, scenario, out):
    cmd = [os.path.join(a.root, "tools", "run-hil"), scenario, "--realtime", "--latency",
           str(a.latency), "--duration", str(a.duration), "--out", out, "--no-plot",
           "--no-candump", "--quiet"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=900,
                       env=dict(os.environ, HIL_BIN=os.path.abspath(a.bin)))
    sys.stdout.write(r.stdout[-4000:])
    sys.stderr.write(r.stderr[-1500:])
    report = os.path.join(out, "realtime_report.json")
    check(os.path.isfile(report), f"{os.path.basename(scenario)}: the run wrote its margin and "
          f"claims (exit {r.returncode})")
    with open(report) as f:
        return r, json.load(f)


def main():
    ap = parser(__doc__, bin_dir=True)
    ap.add_argument("--latency", type=float, default=1.5e-3, help="the injected hold [s]")
    ap.add_argument("--duration", type=float, default=12.0)
    a = ap.parse_args()
    plain = os.path.join(a.root, "scenarios", "paper", "example2_spsd.toml")
    comp = os.path.join(a.root, "scenarios", "variants", "example2_spsd_compensated.toml")
    design = json.loads(subprocess.run([os.path.join(a.bin, "hil-sim"), plain, "--check",
                                        "--json"], check=True, capture_output=True,
                                       text=True).stdout)
    edge = design["max_latency_s"]
    check(0 < edge and 2 * edge <= a.latency,
          f"the injected hold {1e6 * a.latency:.0f} us is at least twice the design check's "
          f"edge {1e6 * edge:.0f} us at 1 kHz")

    with tempfile.TemporaryDirectory(prefix="hil-margin-") as work:
        r, j = run(a, plain, os.path.join(work, "plain"))
        before = [ln for ln in r.stdout.splitlines() if ln.startswith("margin before the run")]
        check(before and "expected OUTSIDE its margin" in before[0],
              "before the run, without compensation: expected outside its margin")
        check(r.stdout.find("margin before the run") < r.stdout.find("real-time run "),
              "the expectation is printed before the run's table")
        check(j["margin"]["verdict"] == "outside" and "OUTSIDE its margin" in r.stdout,
              f"after the run: outside its margin (latency p50 "
              f"{1e6 * j['margin']['latency_p50_s']:.0f} us, edge {1e6 * edge:.0f} us)")
        sat = j["saturated_fraction"]
        check(f"saturated {100 * sat:.3f} % of" in r.stdout,
              f"the saturated share is reported ({100 * sat:.3f} %)")
        check("example2_spsd_compensated.toml" in r.stdout, "the compensated alternative is named")
        check(r.returncode == CLAIM_FAILED and "within its latency margin" in j["claims_failed"],
              f"without compensation the run does not exit 0 (exit {r.returncode}: claims "
              f"failed {j['claims_failed']})")

        r, j = compensated_attempts(a, comp, work)
        check(abs(j["compensation_extra_s"] - a.latency) < 1e-12 and
              abs(j["injected_latency_s"] - a.latency) < 1e-12,
              "the plant held each Command by the latency and the firmware was told it")
        mg = j["margin"]
        check(mg["verdict"] != "outside" and mg["compensation_latency_s"] is not None,
              f"with compensation: inside its margin at p50 (residual p50 "
              f"{1e6 * mg['residual_p50_s']:.0f} us, L_c {1e6 * mg['compensation_latency_s']:.0f}"
              f" us, the run {mg['verdict']} its margin)")
        check("within its latency margin" not in j["claims_failed"],
              "with compensation the latency-margin claim held")
        if r.returncode == 0:
            check(j["claims_failed"] == [], "exit 0: every claim held")
        else:
            check(r.returncode == CLAIM_FAILED and j["claims_failed"] == ["never saturates"],
                  f"exit {r.returncode}: the failed claim is named: {j['claims_failed']} "
                  f"(saturated {100 * j['saturated_fraction']:.3f} %)")


def disturbed(j, period_us=1000.0):
    """The host starved the VM: the plant's own timer woke later than a period at p99 (not
    the loop's doing: it sleeps on its own clock)."""
    return j["plant_wake"].get("p99_us", 0) > period_us


def compensated_attempts(a, scenario, work):
    """The compensated run; again (ATTEMPTS in all) only while it failed a claim on a host
    that starved the VM. Every attempt is reported; the last decides."""
    for attempt in range(1, ATTEMPTS + 1):
        r, j = run(a, scenario, os.path.join(work, f"compensated{attempt}"))
        wake = j["plant_wake"].get("p99_us", 0)
        print(f"compensated, attempt {attempt}: exit {r.returncode}, claims failed "
              f"{j['claims_failed']}, plant wake p99 {wake:.0f} us: host "
              f"{'disturbed' if disturbed(j) else 'quiet'}", flush=True)
        if not (j["claims_failed"] and disturbed(j)):
            break
    return r, j

if __name__ == "__main__":
    main()
