"""Compares an on-target SIL run (hil-mcu-sil-* output) with a host run.

  tools/internal/compare-sil MCU_OUTPUT HOST_DIR [--max-xbar-diff RAD] [--max-rms-ratio R]

MCU_OUTPUT: what tools/run-qemu printed for a hil-mcu-sil-* image (rows
"t_s x_rad xbar_rad u_Nm tau_Nm" every 10 ms, "figure NAME VALUE UNIT" lines).
HOST_DIR: the --out directory of `hil-sim SCENARIO --log-rate 100` (log.csv,
metrics.json), normally the double build.

Prints max |x̄_mcu − x̄_host| over the rows both runs have, both runs' RMS x̄
after 5 s and peak |u|, and fails (exit 1) when a limit is exceeded, the MCU
saturated, or the runs share too few rows.
"""
import argparse
import csv
import json
import math
import sys


def read_mcu(path):
    rows, figures = {}, {}
    with open(path) as f:
        for line in f:
            parts = line.split()
            if not parts or parts[0].startswith("#") or parts[0].startswith("["):
                continue
            if parts[0] == "figure":
                figures[parts[1]] = float(parts[2])
            elif parts[0] == "cost":
                figures["cost_line"] = line.strip()
            elif len(parts) == 5:
                t = round(float(parts[0]), 3)
                rows[t] = float(parts[2])
    return rows, figures


def read_host(directory):
    rows = {}
    with open(f"{directory}/log.csv") as f:
        for r in csv.DictReader(f):
            rows[round(float(r["t_s"]), 3)] = float(r["x_err_rad"])
    with open(f"{directory}/metrics.json") as f:
        metrics = json.load(f)
    return rows, metrics


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mcu_output")
    ap.add_argument("host_dir")
    ap.add_argument("--max-xbar-diff", type=float, default=None, help="limit on max |x̄ difference| [rad]")
    ap.add_argument("--max-rms-ratio", type=float, default=None,
                    help="limit on RMS x̄ after 5 s, MCU / host")
    ap.add_argument("--label", default="mcu")
    a = ap.parse_args()

    mcu_rows, fig = read_mcu(a.mcu_output)
    host_rows, host = read_host(a.host_dir)
    common = sorted(set(mcu_rows) & set(host_rows))
    failures = []
    if len(common) < 0.9 * max(len(host_rows), 1):
        failures.append(f"only {len(common)} of {len(host_rows)} host rows found in the MCU output")
    diff, at = 0.0, 0.0
    for t in common:
        d = abs(mcu_rows[t] - host_rows[t])
        if d > diff:
            diff, at = d, t
    rms_mcu = fig.get("rms_xbar_after_5s", math.nan)
    rms_host = host.get("rms_error_after_5s_rad")  # null: the run is shorter than 5 s
    rms_host = math.nan if rms_host is None else rms_host
    ratio = rms_mcu / rms_host if rms_host > 0 else math.inf
    print(f"compare-sil {a.label}: rows {len(common)}, max |xbar diff| {diff:.3e} rad at t = {at:.2f} s")
    print(f"compare-sil {a.label}: RMS xbar after 5 s {rms_mcu:.4e} rad (host {host['scalar']} "
          f"{rms_host:.4e}, ratio {ratio:.3f}); peak |u| {fig.get('peak_abs_u', math.nan):.3f} "
          f"(host {host['peak_abs_u_Nm']:.3f}) N*m; saturated {fig.get('saturated_fraction', math.nan):.3g}")
    if "cost_line" in fig:
        print(f"compare-sil {a.label}: {fig['cost_line']}")
    if fig.get("saturated_fraction", 1.0) != 0.0:
        failures.append("the MCU run saturated the actuator (or printed no figure)")
    if a.max_xbar_diff is not None and not diff <= a.max_xbar_diff:
        failures.append(f"max |xbar diff| {diff:.3e} > {a.max_xbar_diff:.3e} rad")
    if a.max_rms_ratio is not None and not ratio <= a.max_rms_ratio:
        failures.append(f"RMS ratio {ratio:.3f} > {a.max_rms_ratio}")
    for f in failures:
        print(f"compare-sil {a.label}: FAIL: {f}", file=sys.stderr)
    return 1 if failures else 0
