#!/usr/bin/python3
"""Tests of tools/plot on synthetic run, sweep and timing directories.

Run: /usr/bin/python3 tests/plot/test_plot.py  (CTest: plot_tool, label unit).
Exits 77 (CTest SKIP_RETURN_CODE) when matplotlib or numpy is missing.
The make_* functions also serve to build sample inputs by hand:
  /usr/bin/python3 -c 'import sys; sys.path.insert(0, "tests/plot"); import test_plot as t;
                       t.make_run("/tmp/run")'
"""
import json
import os
import struct
import subprocess
import sys
import tempfile
import unittest

try:
    import matplotlib  # noqa: F401 - tools/plot needs it; skip here if absent
    import numpy as np
except ImportError as e:  # pragma: no cover - environment without the Debian packages
    print(f"skipped: {e}")
    sys.exit(77)

HERE = os.path.dirname(os.path.abspath(__file__))
PLOT = os.environ.get("HIL_PLOT_TOOL", os.path.join(HERE, "..", "..", "tools", "plot"))
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
LOG_HEADER = ("t_s,x_rad,x_d_rad,x_err_rad,xdot_rad_s,xdot_d_rad_s,u_Nm,tau_Nm,delta,"
              "theta_hat1,theta_hat2,theta_hat3,theta_hat4")


def make_run(run_dir, controller="spsd", scenario="synthetic", T_Nm=9.5, rate_hz=100.0,
             duration_s=100.0, error_scale=1.0, latency=False, drop_column=None):
    """A run like Example 1: sinusoid reference, small error, Δ 1 → 0.7 → 1 at 30/70 s."""
    os.makedirs(run_dir, exist_ok=True)
    t = np.arange(0.0, duration_s, 1.0 / rate_hz)
    x_d = np.pi / 4 + np.sin(np.pi * t / 4)
    xdot_d = np.pi / 4 * np.cos(np.pi * t / 4)
    delta = np.where((t >= 30) & (t < 70), 0.7, 1.0)
    x_err = error_scale * (-0.785 * np.exp(-2.0 * t) + 2e-4 * np.sin(3 * t)
                           + 1e-3 * np.exp(-(t - 30).clip(0)) * (t >= 30))
    x = x_d + x_err
    xdot = xdot_d + np.gradient(x_err, t)
    u = 6.0 * np.sin(np.pi * t / 4 + 0.3) / delta + 5.0 * np.exp(-5 * t)
    limit = np.inf if T_Nm is None else T_Nm
    tau = np.clip(delta * u, -limit, limit)
    theta = np.column_stack([1.3e-3 * (1 - np.exp(-t / 5)) / delta,
                             1.7e-3 * (1 - np.exp(-t / 5)), 0.478 * (1 - np.exp(-t / 3)),
                             np.zeros_like(t)])
    columns = [t, x, x_d, x_err, xdot, xdot_d, u, tau, delta, *theta.T]
    names = LOG_HEADER.split(",")
    if latency:
        names.append("latency_s")
        columns.append(2e-4 + 5e-5 * np.abs(np.random.default_rng(1).standard_normal(t.size)))
    if drop_column:
        k = names.index(drop_column)
        del names[k], columns[k]
    np.savetxt(os.path.join(run_dir, "log.csv"), np.column_stack(columns), delimiter=",",
               header=",".join(names), comments="", fmt="%.9g")
    after = t >= min(5.0, t[-1])  # "after 5 s", or the last sample of a shorter run
    metrics = {"scenario": scenario, "controller": controller, "T_Nm": T_Nm,
               "rms_error_rad": float(np.sqrt(np.mean(x_err ** 2))),
               "rms_error_after_5s_rad": float(np.sqrt(np.mean(x_err[after] ** 2))),
               "max_abs_error_after_5s_rad": float(np.max(np.abs(x_err[after]))),
               "peak_abs_u_Nm": float(np.max(np.abs(u))),
               "peak_abs_tau_Nm": float(np.max(np.abs(tau))),
               "saturated_fraction": float(np.mean(np.abs(tau) >= limit)),
               "final_abs_error_rad": float(abs(x_err[-1]))}
    if T_Nm is None:
        del metrics["T_Nm"]
    with open(os.path.join(run_dir, "metrics.json"), "w") as f:
        json.dump(metrics, f, indent=2)
    return run_dir


def make_sweep(sweep_dir, T_Nm=12.0):
    os.makedirs(sweep_dir, exist_ok=True)
    rows = []
    for rate in (1000, 1250, 2000, 5000, 10000):
        for latency in (0.0, 2e-4, 4e-4, 8e-4):
            unstable = latency >= 7e-4 or (rate < 1250 and latency >= 4e-4)
            rows.append((rate, latency, 0.43 if unstable else 5.7e-3 * (1 + latency * 1e3),
                         T_Nm if unstable else 9.9 + latency * 100, 0.36 if unstable else 0.0))
    with open(os.path.join(sweep_dir, "sweep.csv"), "w") as f:
        f.write("rate_hz,latency_s,rms_error_after_5s_rad,peak_abs_tau_Nm,saturated_fraction,"
                "extra\n")
        for row in rows:
            f.write(",".join(f"{v:g}" for v in row) + ",1\n")
    with open(os.path.join(sweep_dir, "metrics.json"), "w") as f:
        json.dump({"scenario": "example2", "controller": "spsd", "T_Nm": T_Nm}, f)
    return sweep_dir


def make_timing(run_dir, periods=20000, cyclictest=True, latency_csv=True):
    os.makedirs(run_dir, exist_ok=True)
    rng = np.random.default_rng(7)
    wake_ns = 8000 + rng.gamma(2.0, 1500.0, periods)
    wake_ns[rng.integers(0, periods, 12)] += 60000  # a few long wake-ups
    compute_ns = 4000 + rng.normal(0, 300, periods).clip(-3000)
    period_ns = 1e6 + rng.normal(0, 2000, periods)
    overrun = (wake_ns + compute_ns > 70000).astype(int)
    table = np.column_stack([np.arange(periods), wake_ns, compute_ns, period_ns, overrun])
    np.savetxt(os.path.join(run_dir, "timing.csv"), table, delimiter=",", comments="",
               header="period,wake_latency_ns,compute_ns,period_ns,overrun", fmt="%d")
    if cyclictest:
        np.savetxt(os.path.join(run_dir, "cyclictest.csv"),
                   6 + rng.gamma(2.0, 1.2, 50000), header="latency_us", comments="",
                   fmt="%.1f")
    if latency_csv:
        np.savetxt(os.path.join(run_dir, "latency.csv"), 2e-4 + rng.gamma(3, 2e-5, periods),
                   header="latency_s", comments="", fmt="%.7g")
    with open(os.path.join(run_dir, "metrics.json"), "w") as f:
        json.dump({"scenario": "example2", "controller": "spsd",
                   "timing": {"rate_hz": 1000, "overruns": int(overrun.sum())}}, f)
    return run_dir


def run_plot(*args):
    return subprocess.run([PLOT, *args], capture_output=True, text=True, timeout=300)


class PlotToolTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="hil_plot_test_")
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def assert_png(self, path, min_bytes=10_000):
        self.assertTrue(os.path.isfile(path), f"{path} not written")
        with open(path, "rb") as f:
            head = f.read(24)
        self.assertEqual(head[:8], PNG_SIGNATURE, f"{path} is not a PNG")
        width, height = struct.unpack(">II", head[16:24])  # IHDR
        self.assertGreater(width, 600, path)
        self.assertGreater(height, 400, path)
        self.assertGreater(os.path.getsize(path), min_bytes, path)

    def assert_ok(self, result):
        self.assertEqual(result.returncode, 0, f"stdout:\n{result.stdout}\nstderr:\n"
                                               f"{result.stderr}")

    def test_run_dir_gives_four_figures_and_prints_their_paths(self):
        run = make_run(os.path.join(self.dir, "run"))
        result = run_plot(run)
        self.assert_ok(result)
        for name in ("error.png", "input.png", "tracking.png", "theta.png"):
            path = os.path.join(run, name)
            self.assert_png(path)
            self.assertIn(path, result.stdout)

    def test_two_runs_and_a_reference_give_overlays_in_out_dir(self):
        spsd = make_run(os.path.join(self.dir, "spsd"), "spsd", "example2", T_Nm=12.0,
                        duration_s=60)
        z00 = make_run(os.path.join(self.dir, "z00"), "z00", "example2", T_Nm=12.0,
                       duration_s=60, error_scale=20.0)
        reference = os.path.join(self.dir, "example2_z00.csv")
        with open(reference, "w") as f:
            f.write("t_s,x_rad,x_d_rad,x_err_rad,u_Nm,tau_Nm\n")
            for t in np.arange(0, 60, 0.01):
                f.write(f"{t:.2f},0,0,{-1.5 * np.exp(-t):.6g},{20 * np.cos(t):.6g},"
                        f"{np.clip(20 * np.cos(t), -12, 12):.6g}\n")
        out = os.path.join(self.dir, "compare")
        result = run_plot(spsd, z00, "--out", out, "--reference", reference)
        self.assert_ok(result)
        for name in ("compare_error.png", "compare_input.png"):
            self.assert_png(os.path.join(out, name))
        self.assert_png(os.path.join(z00, "error.png"))

    def test_run_without_T_and_with_latency_column_still_plots(self):
        run = make_run(os.path.join(self.dir, "rt"), T_Nm=None, latency=True, duration_s=20)
        result = run_plot(run)
        self.assert_ok(result)
        self.assert_png(os.path.join(run, "input.png"))
        self.assert_png(os.path.join(run, "latency_hist.png"))

    def test_missing_column_exits_2_naming_file_and_column(self):
        run = make_run(os.path.join(self.dir, "broken"), drop_column="tau_Nm", duration_s=10)
        result = run_plot(run)
        self.assertEqual(result.returncode, 2, result.stderr)
        self.assertIn("tau_Nm", result.stderr)
        self.assertIn(os.path.join(run, "log.csv"), result.stderr)

    def test_non_numeric_field_exits_2_naming_line_and_column(self):
        run = make_run(os.path.join(self.dir, "garbled"), duration_s=10)
        log = os.path.join(run, "log.csv")
        with open(log) as f:
            lines = f.read().split("\n")
        fields = lines[4].split(",")
        fields[6] = "oops"  # u_Nm
        lines[4] = ",".join(fields)
        with open(log, "w") as f:
            f.write("\n".join(lines))
        result = run_plot(run)
        self.assertEqual(result.returncode, 2, result.stderr)
        self.assertIn("line 5", result.stderr)
        self.assertIn("u_Nm", result.stderr)

    def test_cut_off_last_line_is_ignored_with_a_warning(self):
        run = make_run(os.path.join(self.dir, "cut"), duration_s=10)
        with open(os.path.join(run, "log.csv"), "a") as f:
            f.write("9.99,1.2,")
        result = run_plot(run)
        self.assert_ok(result)
        self.assertIn("incomplete", result.stderr)

    def test_empty_cells_and_null_metrics_are_states_not_errors(self):
        # A real-time log.csv leaves latency_s empty for a period whose command never
        # came; a run shorter than 5 s writes null "after 5 s" figures.
        run = make_run(os.path.join(self.dir, "gaps"), duration_s=4, latency=True)
        log = os.path.join(run, "log.csv")
        with open(log) as f:
            lines = f.read().splitlines()
        for k in (1, 2, len(lines) // 2, len(lines) - 1):
            lines[k] = lines[k][:lines[k].rindex(",") + 1]  # empty latency_s cell
        with open(log, "w") as f:
            f.write("\n".join(lines) + "\n")
        path = os.path.join(run, "metrics.json")
        with open(path) as f:
            metrics = json.load(f)
        metrics["rms_error_after_5s_rad"] = None
        metrics["rms_error_after_5s_rad_reason"] = "no period after 5 s"
        with open(path, "w") as f:
            json.dump(metrics, f)
        self.assert_ok(run_plot(run))

    def test_missing_log_exits_2_naming_the_file(self):
        empty = os.path.join(self.dir, "empty")
        os.makedirs(empty)
        result = run_plot(empty)
        self.assertEqual(result.returncode, 2)
        self.assertIn(os.path.join(empty, "log.csv"), result.stderr)
        self.assertIn("not found", result.stderr)

    def test_sweep_gives_heat_maps(self):
        sweep = make_sweep(os.path.join(self.dir, "sweep"))
        result = run_plot("--sweep", sweep)
        self.assert_ok(result)
        self.assert_png(os.path.join(sweep, "sweep.png"))

    def test_sweep_missing_column_exits_2(self):
        sweep = os.path.join(self.dir, "bad_sweep")
        os.makedirs(sweep)
        with open(os.path.join(sweep, "sweep.csv"), "w") as f:
            f.write("rate_hz,latency_s,peak_abs_tau_Nm\n1000,0,9\n")
        result = run_plot("--sweep", sweep)
        self.assertEqual(result.returncode, 2)
        self.assertIn("rms_error_after_5s_rad", result.stderr)

    def test_timing_gives_histograms_and_trace(self):
        run = make_timing(os.path.join(self.dir, "timing"))
        result = run_plot("--timing", run)
        self.assert_ok(result)
        for name in ("timing_hist.png", "timing_trace.png", "latency_hist.png"):
            self.assert_png(os.path.join(run, name))

    def test_timing_without_timing_csv_exits_2(self):
        run = os.path.join(self.dir, "no_timing")
        os.makedirs(run)
        result = run_plot("--timing", run)
        self.assertEqual(result.returncode, 2)
        self.assertIn("timing.csv", result.stderr)


if __name__ == "__main__":
    unittest.main()
