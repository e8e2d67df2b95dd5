#!/usr/bin/python3
"""The real-time margin's verdicts and words (label unit, no bus): tools/hilbench/
realtime_margin.py on figures, tools/realtime-report on synthetic run directories (exit 6 for
a failed claim, the words following the counts), hil-plant --latency refused when invalid.

  margin_report_test.py --root SOURCE_DIR --bin BIN_DIR
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = BIN = None
EDGE_S = 631e-6  # Example 2 at 1 kHz (hil-sim --check --json: max_latency_s)


def rm():
    sys.path.insert(0, os.path.join(ROOT, "tools"))
    from hilbench import realtime_margin
    return realtime_margin


class MarginVerdicts(unittest.TestCase):
    def test_verdict_by_quantile(self):
        m = rm()
        self.assertEqual(m.margin(300e-6, 600e-6, EDGE_S)["verdict"], m.INSIDE)
        self.assertEqual(m.margin(300e-6, 800e-6, EDGE_S)["verdict"], m.TAIL_OUTSIDE)
        self.assertEqual(m.margin(2e-3, 2.2e-3, EDGE_S)["verdict"], m.OUTSIDE)

    def test_compensation_counts_the_residual(self):
        m = rm()
        mg = m.margin(2.0e-3, 2.3e-3, EDGE_S, comp_s=1.9e-3)
        self.assertEqual(mg["verdict"], m.INSIDE)
        self.assertAlmostEqual(mg["residual_p99_s"], 0.4e-3)
        # L_c far below the latency: the residual is past the edge.
        self.assertEqual(m.margin(2.0e-3, 2.3e-3, EDGE_S, comp_s=0.3e-3)["verdict"], m.OUTSIDE)

    def test_compensation_latency_by_mode(self):
        m = rm()
        self.assertIsNone(m.compensation_latency_s("off", 5e-4, 1e-3, 2e-3))
        self.assertAlmostEqual(m.compensation_latency_s("fixed", 5e-4, 1e-3, 2e-3), 1.5e-3)
        self.assertAlmostEqual(m.compensation_latency_s("measured", 5e-4, 1e-3, 2e-3), 2e-3)
        self.assertAlmostEqual(m.compensation_latency_s("measured", 5e-4, 1e-3, 2e-3, 1.8e-3),
                               1.8e-3)

    def test_before_run_adds_the_hold(self):
        m = rm()
        design = {"max_latency_s": EDGE_S, "period_s": 1e-3}
        plain = m.before_run(design, 250e-6, 320e-6, 1.5e-3, "off", 0.0)
        self.assertEqual(plain["verdict"], m.OUTSIDE)
        self.assertIn("expected OUTSIDE its margin", m.margin_words(plain, "before"))
        comp = m.before_run(design, 250e-6, 320e-6, 1.5e-3, "measured", 5e-4)
        self.assertEqual(comp["verdict"], m.INSIDE)
        self.assertIn("expected inside its margin", m.margin_words(comp, "before"))
        self.assertEqual(m.before_run(design, 250e-6, 320e-6, 0.0, "off", 0.0)["verdict"],
                         m.INSIDE)

    def test_no_margin_at_all_is_said(self):
        m = rm()
        mg = m.margin(100e-6, 200e-6, 0.0)
        self.assertEqual(mg["verdict"], m.OUTSIDE)
        self.assertIn("no latency margin at this rate", m.margin_words(mg, "after"))


class Claims(unittest.TestCase):
    def test_never_saturate_basis(self):
        m = rm()
        design = {"T_Nm": 12.0, "input_bound_Nm": 25.0, "input_bound_within_T": False,
                  "input_bound_tight_within_T": False}
        claimed, why = m.never_saturate_basis(design, {"saturated_fraction": 0.0})
        self.assertTrue(claimed)
        self.assertIn("ideal run", why)
        self.assertIn("does not prove it", why)
        self.assertFalse(m.never_saturate_basis(design, {"saturated_fraction": 0.005})[0])
        self.assertFalse(m.never_saturate_basis(design, None)[0])
        proven = dict(design, input_bound_within_T=True, input_bound_Nm=10.0)
        claimed, why = m.never_saturate_basis(proven, None)
        self.assertTrue(claimed)
        self.assertIn("below T", why)

    def test_saturated_period_fails_the_claim(self):
        m = rm()
        basis = (True, "its ideal run saturates in no period")
        inside = m.margin(300e-6, 500e-6, EDGE_S)
        cl = m.claims(0.356, 20000, basis, [], inside)
        self.assertEqual([(n, h) for n, h, _ in cl],
                         [("within its latency margin", True), ("never saturates", False)])
        self.assertIn("FAILED: saturated 35.600 % of 20000 periods", cl[1][2])
        self.assertTrue(all(h for _, h, _ in m.claims(0.0, 20000, basis, [], inside)))

    def test_outside_fails_unless_expected(self):
        m = rm()
        outside = m.margin(2e-3, 2.5e-3, EDGE_S)
        cl = m.claims(0.0, 100, (False, ""), [], outside)
        self.assertEqual([(n, h) for n, h, _ in cl], [("within its latency margin", False)])
        cl = m.claims(0.0, 100, (False, ""), ["outside-margin"], outside)
        self.assertEqual([(n, h) for n, h, _ in cl], [("outside-margin", True)])
        tail = m.margin(300e-6, 800e-6, EDGE_S)
        cl = m.claims(0.0, 100, (False, ""), ["inside-margin"], tail)
        self.assertEqual([(n, h) for n, h, _ in cl],
                         [("within its latency margin", True), ("inside-margin", False)])
        cl = m.claims(0.0, 100, (False, ""), ["never-saturates"], tail)
        self.assertEqual(cl[-1][:2], ("never saturates", True))


def run_dir(base, name, latency_us, saturated, fw_extra=None, sent=20000, steps=19239,
            skipped=300, safe=0):
    """A real-time run directory with what tools/realtime-report reads."""
    d = os.path.join(base, name)
    os.makedirs(d)
    hold = 1.5e-3 if latency_us > 1000 else 0.0
    metrics = {
        "scenario": "example2_spsd", "control_rate_hz": 1000.0, "periods": 20000,
        "rms_error_after_5s_rad": 0.4, "saturated_fraction": saturated,
        "timing": {
            "command_latency_samples": steps, "command_latency_p50_us": latency_us - 1500 * (
                hold > 0), "command_latency_p99_us": latency_us + 200 - 1500 * (hold > 0),
            "command_latency_p999_us": 900, "command_latency_max_us": 1000,
            "effective_latency_samples": steps, "effective_latency_p50_us": latency_us,
            "effective_latency_p99_us": latency_us + 200, "injected_latency_s": hold,
            "states_in_period": steps, "states_unanswered_in_period": skipped,
            "bus": {"states_sent": sent},
            "supervision": {"safe_entries": 3, "safe_periods": 12}}}
    fw = {"trigger": "state", "latency_compensation": "off", "steps": steps,
          "safe_periods": safe, "safe_entries": 1 if safe else 0,
          "timing": {"periods": steps, "skipped_states": skipped}}
    fw.update(fw_extra or {})
    for fname, doc in (("metrics.json", metrics), ("firmware.json", fw)):
        with open(os.path.join(d, fname), "w") as f:
            json.dump(doc, f)
    return d


class Report(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="margin-report-")
        base = self.tmp.name
        self.design = os.path.join(base, "design.json")
        with open(self.design, "w") as f:
            json.dump({"max_latency_s": EDGE_S, "period_s": 1e-3, "T_Nm": 12.0,
                       "input_bound_Nm": 25.0, "input_bound_within_T": False,
                       "input_bound_tight_within_T": False}, f)
        self.ideal = os.path.join(base, "ideal")
        os.makedirs(self.ideal)
        with open(os.path.join(self.ideal, "metrics.json"), "w") as f:
            json.dump({"saturated_fraction": 0.0, "rms_error_after_5s_rad": 3e-3}, f)
        self.base = base

    def tearDown(self):
        self.tmp.cleanup()

    def report(self, d, *extra):
        out = os.path.join(d, "report.json")
        r = subprocess.run([os.path.join(ROOT, "tools", "realtime-report"), d, "--lockstep",
                            self.ideal, "--design", self.design, "--json", out, *extra],
                           capture_output=True, text=True)
        with open(out) as f:
            return r, json.load(f)

    def test_outside_and_saturated_exits_6_with_its_share(self):
        d = run_dir(self.base, "plain", 2100, 0.356)
        r, j = self.report(d)
        self.assertEqual(r.returncode, 6, r.stdout + r.stderr)
        self.assertIn("OUTSIDE its margin", r.stdout)
        self.assertIn("saturated 35.600 % of 20000 periods", r.stdout)
        self.assertIn("scenarios/variants/example2_spsd_compensated.toml", r.stdout)
        self.assertEqual(j["margin"]["verdict"], "outside")
        self.assertEqual(sorted(j["claims_failed"]),
                         ["never saturates", "within its latency margin"])

    def test_inside_and_unsaturated_exits_0(self):
        d = run_dir(self.base, "fine", 400, 0.0)
        r, j = self.report(d)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("inside its margin", r.stdout)
        self.assertNotIn("alternative", r.stdout)
        self.assertEqual(j["claims_failed"], [])

    def test_inside_but_saturated_still_fails(self):
        r, _ = self.report(run_dir(self.base, "sat", 400, 0.0265))
        self.assertEqual(r.returncode, 6)
        self.assertIn("claim never saturates: FAILED", r.stdout)

    def test_without_design_only_expectations_are_claims(self):
        d = run_dir(self.base, "nodesign", 2100, 0.0005)
        tool = os.path.join(ROOT, "tools", "realtime-report")
        r = subprocess.run([tool, d, "--lockstep", self.ideal], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("margin: not stated (no --design)", r.stdout)
        r = subprocess.run([tool, d, "--lockstep", self.ideal, "--expect", "never-saturates"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 6, r.stdout + r.stderr)

    def test_expect_outside_holds_on_an_outside_run(self):
        r, j = self.report(run_dir(self.base, "exp", 2100, 0.0), "--expect", "outside-margin")
        self.assertEqual(r.returncode, 0, r.stdout)
        self.assertEqual(j["claims_failed"], [])

    def test_period_words_follow_the_counts(self):
        # 20000 plant periods, 19700 States sent, 19239 steps, 300 skipped, 0 safe: the
        # 761 others are 300 without a State of their own, 300 skipped, 161 not served.
        d = run_dir(self.base, "acct", 400, 0.0, sent=19700)
        r, j = self.report(d)
        words = j["accounting"]
        self.assertIn("stepped 19239 of the plant's 20000 periods", words)
        self.assertIn("of the other 761: 300 the plant integrated in late wakes", words)
        self.assertIn("300 States skipped in backlogs", words)
        self.assertIn("161 States not served", words)
        self.assertNotIn("safe state", words, "no safe-state periods counted: none named")
        self.assertIn("firmware 0 (0 periods)", r.stdout)
        self.assertIn("plant's drive timeout 3 (12 periods", r.stdout)

    def test_safe_periods_are_named_when_counted(self):
        d = run_dir(self.base, "safe", 400, 0.0, sent=20000, safe=461)
        _, j = self.report(d)
        self.assertIn("461 periods in the firmware's safe state", j["accounting"])
        self.assertNotIn("not served", j["accounting"])


class PlantLatencyFlag(unittest.TestCase):
    def test_invalid_latency_is_refused_with_exit_2(self):
        scenario = os.path.join(ROOT, "scenarios", "paper", "example2_spsd.toml")
        with tempfile.TemporaryDirectory() as out:
            for bad in ("-0.001", "nan", "inf", "0.07"):  # 0.07 s: past the queue's 60 periods
                r = subprocess.run([os.path.join(BIN, "hil-plant"), scenario, "--realtime",
                                    "--latency", bad, "--out", out, "--iface", "nosuch0"],
                                   capture_output=True, text=True, timeout=30)
                self.assertEqual(r.returncode, 2, f"--latency {bad}: {r.stderr}")
                self.assertIn("--latency", r.stderr)

    def test_firmware_refuses_a_bad_extra_latency(self):
        scenario = os.path.join(ROOT, "scenarios", "paper", "example2_spsd.toml")
        for bad in ("-0.001", "nan", "2"):
            r = subprocess.run([os.path.join(BIN, "hil-firmware"), scenario, "--realtime",
                                "--extra-latency", bad, "--iface", "nosuch0"],
                               capture_output=True, text=True, timeout=30)
            self.assertEqual(r.returncode, 2, f"--extra-latency {bad}: {r.stderr}")

    def test_run_hil_refuses_a_bad_latency_or_expectation(self):
        scenario = os.path.join(ROOT, "scenarios", "paper", "example2_spsd.toml")
        tool = os.path.join(ROOT, "tools", "run-hil")
        for args in (["--latency", "-1"], ["--latency", "x"], ["--realtime", "--expect", "fine"],
                     ["--lockstep", "--expect", "inside-margin"]):
            r = subprocess.run([tool, scenario] + args, capture_output=True, text=True,
                               timeout=30)
            self.assertEqual(r.returncode, 2, f"{args}: {r.stderr}")


if __name__ == "__main__":
    import argparse
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", required=True)
    ap.add_argument("--bin", required=True)
    a, rest = ap.parse_known_args()
    ROOT, BIN = a.root, a.bin
    unittest.main(argv=[sys.argv[0]] + rest)
