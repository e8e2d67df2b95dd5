// hil-test's reader, check measurements and reports, in process.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "hil_plant/test_runner/checks.hpp"
#include "hil_plant/test_runner/report.hpp"
#include "hil_plant/test_runner/scenario_edit.hpp"
#include "hil_plant/test_runner/test_file.hpp"

namespace t = hil::plant::test;

namespace {

const std::string kEx2 = std::string(HIL_SOURCE_DIR) + "/scenarios/paper/example2_spsd.toml";

std::string Head(const std::string& modes = "[\"sim\"]") {
  return "scenario = \"" + kEx2 + "\"\nmodes = " + modes + "\n";
}

hil::config::Loaded<t::Case> Load(const std::string& text) {
  return t::LoadCaseText(text, "case.toml");
}

TEST(HilTestFile, DeltaActionsRewriteTheSchedule) {
  auto c = Load(Head() +
                "[[action]]\nkind = \"delta\"\nat_s = 12.0\nuntil_s = 14.0\ndelta = 0.6\n"
                "[[action]]\nkind = \"delta\"\nat_s = 45.0\ndelta = 0.7\n"
                "[[action]]\nkind = \"delta_clear\"\nat_s = 50.0\n"
                "[[check]]\nkind = \"rms_error\"\nmax = 1.0\n");
  ASSERT_TRUE(c) << c.error.Message();
  const auto& s = c->scenario.plant.schedule;
  // Δ(t) = 1, 0.5 from 10, 0.6 on [12, 14), 0.5, 0.8 from 30, 1 from 40, 0.7 on [45, 50), 1.
  const double at[] = {5, 11, 13, 20, 35, 42, 47, 55};
  const double want[] = {1, 0.5, 0.6, 0.5, 0.8, 1, 0.7, 1};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(s.ValueAt(at[i]), want[i]) << "t = " << at[i];
}

TEST(HilTestFile, OverridesAndWindowsLandInTheScenario) {
  auto c = Load(Head() +
                "[overrides]\nrun.duration_s = 8.0\n\"fault.bus.corrupt_share\" = 0.02\n"
                "[[action]]\nkind = \"sensor_nan\"\nat_s = 3.0\nuntil_s = 3.5\n"
                "[[action]]\nkind = \"link_loss\"\nat_s = 4.0\nuntil_s = 4.25\nshare = 1\n"
                "[[check]]\nkind = \"never_saturated\"\n");
  ASSERT_TRUE(c) << c.error.Message();
  EXPECT_EQ(c->scenario.controller.run.duration_s, 8.0);
  EXPECT_EQ(c->scenario.plant.bus_faults.corrupt_share, 0.02);
  EXPECT_EQ(c->scenario.plant.sensor.nan_from_s, 3.0);
  EXPECT_EQ(c->scenario.plant.sensor.nan_s, 0.5);
  EXPECT_EQ(c->scenario.plant.bus_faults.outage_start_s, 4.0);
  EXPECT_EQ(c->scenario.plant.bus_faults.outage_s, 0.25);
  ASSERT_EQ(c->checks.size(), 1u);
  EXPECT_EQ(c->checks[0].t0_s, 0.0);
  EXPECT_EQ(c->checks[0].t1_s, 8.0);  // the default window: the whole run
}

TEST(HilTestFile, InlineTableReplacesTheReference) {
  auto c = Load(Head() +
                "[overrides]\nreference = { shape = \"minimum_jerk\", start_rad = 0.0, "
                "goal_rad = 0.5, duration_s = 0.2 }\n"
                "[[check]]\nkind = \"overshoot\"\nmax = 0.1\n");
  ASSERT_TRUE(c) << c.error.Message();
  EXPECT_EQ(c->scenario.controller.reference.At(10.0).position_rad, 0.5);
}

struct Bad {
  const char* body;
  const char* key;
  const char* reason;
};

TEST(HilTestFile, RefusalsNameTheKeyAndTheReason) {
  const Bad cases[] = {
      {"[[check]]\nkind = \"rms_eror\"\nmax = 1\n", "check[0].kind", "unknown value"},
      {"[[check]]\nkind = \"rms_error\"\n", "check[0].max", "missing bound"},
      {"[[check]]\nkind = \"bit_identical\"\n", "check[0].kind", "cannot be evaluated in mode sim"},
      {"[[check]]\nkind = \"rms_error\"\nwindow = [1, 61]\nmax = 1\n", "check[0].window",
       "past the run's duration"},
      {"[[check]]\nkind = \"rms_error\"\nwindow = [3, 2]\nmax = 1\n", "check[0].window",
       "t0_s < t1_s"},
      {"[[check]]\nkind = \"rms_error\"\nmin = 2\nmax = 1\n", "check[0].min", "must not exceed"},
      {"[[check]]\nkind = \"settling_time\"\nmax = 1\n", "check[0].band_rad", "missing"},
      {"[[check]]\nkind = \"u_grows\"\nmin = 1\n", "check[0].baseline", "missing"},
      {"[overrides]\nreference.shape = \"sawtooth\"\n[[check]]\nkind = \"rms_error\"\nmax = 1\n",
       "reference.shape", "unknown value"},
      {"[overrides]\nrun.duration_s.x = 1\n[[check]]\nkind = \"rms_error\"\nmax = 1\n",
       "overrides.run.duration_s.x", "not a table"},
      {"[[action]]\nkind = \"sensor_nan\"\nat_s = 1.0\n[[check]]\nkind = \"rms_error\"\nmax = 1\n",
       "action[0].until_s", "missing"},
      {"[[action]]\nkind = \"sensor_nan\"\nat_s = 1.0\nuntil_s = 1.1\n[[action]]\n"
       "kind = \"sensor_nan\"\nat_s = 2.0\nuntil_s = 2.1\n[[check]]\nkind = \"rms_error\"\nmax = "
       "1\n",
       "action[1]", "one action of this kind"},
      {"[[check]]\nkind = \"rms_error\"\nmax = 1\n[[check]]\nkind = \"rms_error\"\nmax = 2\n",
       "check[1].name", "names another check"},
      {"colour = 1\n[[check]]\nkind = \"rms_error\"\nmax = 1\n", "colour", "unknown key"},
      {"[[action]]\nkind = \"delta\"\nat_s = 2.0\ndelta = 0.5\nlive = true\n[[check]]\n"
       "kind = \"rms_error\"\nmax = 1\n",
       "action[0].live", "needs a bus"},
      {"[[action]]\nkind = \"sensor_nan\"\nat_s = 2.0\nuntil_s = 3.0\nlive = true\n[[check]]\n"
       "kind = \"rms_error\"\nmax = 1\n",
       "action[0].live", "only for delta and link_loss"},
  };
  for (const Bad& b : cases) {
    auto c = Load(Head() + b.body);
    ASSERT_FALSE(c) << b.body;
    EXPECT_EQ(c.error.file, "case.toml") << b.body;
    EXPECT_EQ(c.error.key, b.key) << b.body << " -> " << c.error.Message();
    EXPECT_NE(c.error.reason.find(b.reason), std::string::npos) << c.error.Message();
  }
}

TEST(HilTestFile, LiveActionsBecomeFaultFramesOverTheBus) {
  auto c =
      Load(Head("[\"lockstep\"]") +
           "[[action]]\nkind = \"delta\"\nat_s = 2.0\nuntil_s = 4.0\ndelta = 0.5\nlive = true\n"
           "[[action]]\nkind = \"link_loss\"\nat_s = 5.0\nshare = 0.2\nlive = true\n"
           "[[check]]\nkind = \"rms_error\"\nmax = 1\n");
  ASSERT_TRUE(c) << c.error.Message();
  EXPECT_EQ(c->live_faults, (std::vector<std::string>{"2:0.5", "4:--clear", "5:--loss 0.2"}));
  EXPECT_EQ(c->scenario.plant.schedule.ValueAt(3.0), 1.0);  // not in the scenario's schedule
  auto bad = Load(Head("[\"lockstep\"]") +
                  "[[action]]\nkind = \"delta\"\nat_s = 2.0\ndelta = 0.5\nlive = true\n"
                  "[[check]]\nkind = \"bit_identical\"\n");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error.reason.find("cannot replay"), std::string::npos) << bad.error.Message();
}

TEST(HilTestFile, CheckModesSubsetTheCase) {
  auto c = Load(Head("[\"sim\", \"lockstep\"]") +
                "[[check]]\nkind = \"bit_identical\"\nmodes = [\"lockstep\"]\n"
                "[[check]]\nkind = \"rms_error\"\nmax = 1\n");
  ASSERT_TRUE(c) << c.error.Message();
  EXPECT_EQ(c->For(t::Mode::kSim).checks.size(), 1u);
  EXPECT_EQ(c->For(t::Mode::kLockstep).checks.size(), 2u);
}

// A run directory with a synthetic log: x̄ = 0.5·e^(−t/0.2) (settles into
// 0.01 rad at 0.2·ln 50 = 0.782 s), x overshooting a 1 rad step by 5 %,
// saturated over [1, 1.1) s, torque off from 2.0 s.
std::string SyntheticRun() {
  const std::string dir = testing::TempDir() + "/hil_test_synthetic";
  std::filesystem::create_directories(dir);
  std::ofstream out(dir + "/log.csv");
  out << "t_s,x_rad,x_d_rad,x_err_rad,xdot_rad_s,xdot_d_rad_s,u_Nm,tau_Nm,delta,theta_hat1,"
         "theta_hat2,theta_hat3,theta_hat4,plant_safe\n";
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * 1e-3;
    const double err = 0.5 * std::exp(-t / 0.2);
    const double x_d = t < 0.5 ? 0.0 : 1.0;
    const double x = std::fabs(t - 0.7) < 1e-9 ? 1.05 : x_d + err;
    const double u = t >= 1.0 && t < 1.1 - 1e-9 ? 12.0 : 2.0;
    const bool off = t >= 2.0;
    char row[256];
    std::snprintf(row, sizeof row, "%.17g,%.17g,%.17g,%.17g,0,0,%.17g,%.17g,1,0,0,0,0,%d\n", t, x,
                  x_d, err, u, off ? 0.0 : u, off ? 1 : 0);
    out << row;
  }
  return dir;
}

t::Check MakeCheck(t::CheckKind kind, double t0, double t1) {
  t::Check c;
  c.name = t::ToString(kind);
  c.kind = kind;
  c.t0_s = t0;
  c.t1_s = t1;
  c.max = 1e9;
  return c;
}

TEST(HilTestChecks, MeasuresOnASyntheticLog) {
  t::Case cs;
  cs.name = "synthetic";
  auto settle = MakeCheck(t::CheckKind::kSettlingTime, 0.0, 1.9);
  settle.band_rad = 0.01;
  cs.checks = {settle,
               MakeCheck(t::CheckKind::kOvershoot, 0.0, 1.9),
               MakeCheck(t::CheckKind::kSaturatedShare, 0.0, 1.999),
               MakeCheck(t::CheckKind::kNeverSaturated, 1.2, 1.9),
               MakeCheck(t::CheckKind::kSafeStateWithin, 1.5, 3.0),
               MakeCheck(t::CheckKind::kMaxAbsTauOverT, 0.0, 3.0)};
  cs.checks[3].max.reset();
  t::RunFiles f;
  f.run_dir = SyntheticRun();
  f.torque_limit_Nm = 12.0;
  f.control_rate_hz = 1000.0;
  const auto o = t::Evaluate(cs, f);
  ASSERT_EQ(o.size(), 6u);
  EXPECT_NEAR(*o[0].value, 0.2 * std::log(50.0), 1.5e-3);
  EXPECT_NEAR(*o[1].value, 0.05, 1e-12);
  EXPECT_NEAR(*o[2].value, 100.0 / 2000.0, 1e-12);
  EXPECT_EQ(*o[3].value, 0.0);
  EXPECT_EQ(o[3].verdict, t::Verdict::kPass);
  EXPECT_EQ(*o[4].value, 500.0);  // periods from 1.5 s to 2.0 s
  EXPECT_EQ(*o[5].value, 1.0);
  // The same saturated window judged against a bound it breaks.
  cs.checks[2].max = 0.01;
  EXPECT_EQ(t::Evaluate(cs, f)[2].verdict, t::Verdict::kFail);
}

TEST(HilTestReport, JunitCountsAndEncoders) {
  EXPECT_EQ(t::Base64("Man"), "TWFu");
  EXPECT_EQ(t::Base64("Ma"), "TWE=");
  EXPECT_EQ(t::Base64("M"), "TQ==");
  EXPECT_EQ(t::Escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
  t::Case cs;
  cs.name = "c";
  t::CaseResult r;
  r.test = &cs;
  t::Outcome pass, fail, error;
  pass.verdict = t::Verdict::kPass;
  fail.verdict = t::Verdict::kFail;
  error.verdict = t::Verdict::kError;
  r.outcomes = {pass, fail, error, pass};
  const std::string x = t::JunitXml({r}, "sim");
  EXPECT_NE(x.find("<testsuites name=\"hil-test sim\" tests=\"4\" failures=\"1\" errors=\"1\""),
            std::string::npos)
      << x;
  EXPECT_TRUE(r.Failed());
}

}  // namespace
