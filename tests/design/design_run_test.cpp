// The design checker against runs and the hil-sim command line:
//  - on Example 2 with g(x) = x (Assumption 1 fails), --check says so in its
//    text, and its input bound is at least max_t M1 + M2 + ‖X(t)‖·‖M_a‖
//    along a hil-sim run (X from the controller's regressor on the run's x);
//  - --check on Z00 and PD scenarios prints their sampling check and
//    actuator bound and says which guarantees do not apply;
//  - --check --json parses and holds the keys scripts use.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "common/design/design_check.hpp"
#include "common/host/output_files.hpp"
#include "hil_plant/run/design_report.hpp"
#include "tests/closed_loop/closed_loop_support.hpp"

namespace hil::control {
namespace {

std::string Variant(const std::string& name) {
  return std::string(HIL_SOURCE_DIR) + "/scenarios/variants/" + name + ".toml";
}

config::Scenario LoadFile(const std::string& path) {
  auto r = config::LoadScenario(path);
  if (!r) {
    ADD_FAILURE() << r.error.Message();
    return config::Scenario{};
  }
  return *r.value;
}

// stdout of `hil-sim ARGS` (exit code in *rc).
std::string HilSim(const std::string& args, int* rc) {
  const std::string cmd = std::string(HIL_SIM_PATH) + " " + args + " 2>&1";
  FILE* f = popen(cmd.c_str(), "r");
  std::string out;
  if (!f) return out;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
  *rc = pclose(f);
  return out;
}

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(DesignRun, LinearRestoringForceFailsAssumption1AndBoundsTheRun) {
  const config::Scenario s = LoadFile(Variant("example2_linear_g"));
  ASSERT_EQ(s.plant.params.g.shape, model::RestoringShape::kLinear);
  const DesignReport r = CheckDesign(plant::DesignInputsFor(s, 1000.0, 0.0));
  EXPECT_FALSE(r.restoring_bounded);
  EXPECT_EQ(r.position_range, PositionRange::kPlantReach);
  EXPECT_FALSE(r.guaranteed);

  int rc = -1;
  const std::string text = HilSim(Variant("example2_linear_g") + " --check", &rc);
  EXPECT_EQ(rc, 0) << text;
  EXPECT_TRUE(Has(text, "Assumption 1 (|alpha*g(x)| <= B_RF) FAILS: g(x) = x is unbounded")) << text;
  EXPECT_TRUE(Has(text, "|x| <= ")) << text;  // says which range
  EXPECT_EQ(text, plant::DesignText(r));

  // The run: every period's x, the regressor the controller forms from it.
  const auto run = hil::testing::RunScenario(s);
  ASSERT_EQ(run.log.rows().size(), 60000u);
  const auto& c = s.controller.spsd;
  const double m12 = c.sigma1.Bound() + c.sigma2.Bound();
  double ma2 = 0.0;
  for (const auto& sa : c.sigma_a) ma2 += sa.Bound() * sa.Bound();
  double max_bound = 0.0, max_x = 0.0;
  for (const auto& row : run.log.rows()) {
    const auto ref = s.controller.reference.At(row.t_s);
    const Vec4<double> x = Regressor(c.g, c.beta, row.x_rad, ref);
    max_bound = std::max(max_bound, m12 + x.norm() * std::sqrt(ma2));
    max_x = std::max(max_x, std::fabs(row.x_rad));
  }
  EXPECT_GT(max_bound, 12.0);  // the run's own bound is above T (it saturates)
  EXPECT_GE(r.input_bound_Nm, max_bound);
  EXPECT_LE(max_x, r.reach_rad);
  // The unguaranteed tracking-range figure happens to hold on this run too.
  EXPECT_GE(r.input_bound_tracking_Nm, max_bound);
  std::printf("run: max M1+M2+|X||Ma| = %.4g N*m, max |x| = %.4g rad; checker %.4g N*m "
              "(reach %.4g rad), tracking range %.4g N*m\n",
              max_bound, max_x, r.input_bound_Nm, r.reach_rad, r.input_bound_tracking_Nm);
}

TEST(DesignRun, Z00CheckPrintsSamplingActuatorBoundAndWhatDoesNotApply) {
  int rc = -1;
  const std::string text =
      HilSim(std::string(HIL_SOURCE_DIR) + "/scenarios/paper/example2_z00.toml --check", &rc);
  EXPECT_EQ(rc, 0) << text;
  EXPECT_TRUE(Has(text, "loop pole 50.48 rad/s")) << text;
  EXPECT_TRUE(Has(text, "|u| <= B + (K1 + K2) = 1 + 33 = 34 N*m")) << text;
  EXPECT_TRUE(Has(text, "NOT below T")) << text;
  EXPECT_TRUE(Has(text, "guarantees that do not apply to z00")) << text;
  EXPECT_FALSE(Has(text, "covers SP-SD only")) << text;
}

TEST(DesignRun, PdCheckPrintsSamplingActuatorBoundAndWhatDoesNotApply) {
  const config::Scenario s = LoadFile(Variant("example2_pd"));
  const DesignReport r = CheckDesign(plant::DesignInputsFor(s, 1000.0, 0.0));
  // M1 + M2 = 7 plus sup|m ẍ_d + f_v ẋ_d + f_c tanh(ẋ_d)| + α (|sin| ≤ 1).
  double ff = 0.0;
  for (int i = 0; i <= 20000; ++i) {
    const auto ref = s.controller.reference.At(60.0 * i / 20000);
    ff = std::max(ff, std::fabs(0.0495 * ref.acceleration_rad_s2 + 0.093 * ref.velocity_rad_s +
                                0.01 * std::tanh(ref.velocity_rad_s)));
  }
  EXPECT_NEAR(r.input_bound_Nm, 7.0 + ff + 1.61865, 1e-9);
  EXPECT_TRUE(r.input_bound_ok);
  const auto run = hil::testing::RunScenario(s, 0, -1, false);
  EXPECT_LE(run.m.peak_abs_u_Nm, r.input_bound_Nm);
  int rc = -1;
  const std::string text = HilSim(Variant("example2_pd") + " --check", &rc);
  EXPECT_EQ(rc, 0) << text;
  EXPECT_TRUE(Has(text, "actuator bound (PD + feedforward)")) << text;
  EXPECT_TRUE(Has(text, "loop pole 196.2 rad/s")) << text;
  EXPECT_TRUE(Has(text, "guarantees that do not apply to pd")) << text;
}

TEST(DesignRun, CheckJsonParsesAndHoldsTheKeys) {
  int rc = -1;
  const std::string out = HilSim(
      std::string(HIL_SOURCE_DIR) + "/scenarios/paper/example2_spsd.toml --check --json --rate 500",
      &rc);
  EXPECT_EQ(rc, 0) << out;
  const host::Json j = host::Json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  for (const char* k :
       {"controller", "scenario", "period_s", "latency_s", "T_Nm", "assumption1_restoring_bounded",
        "assumption2_holds", "assumption3_fault_schedule_ok", "assumption4_reference_bounded",
        "epsilon_bound", "epsilon_within_bound", "input_bound_Nm", "input_bound_within_T",
        "position_range", "loop_pole_rad_s", "phase_lag_rad", "sampling_ok",
        "sampling_check_is_heuristic", "sampling_calibration_misses", "guaranteed"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["controller"], "spsd");
  EXPECT_EQ(j["sampling_ok"], false);  // 500 Hz saturates (calibration)
  EXPECT_DOUBLE_EQ(j["period_s"].get<double>(), 2e-3);
  const std::string z00 = HilSim(
      std::string(HIL_SOURCE_DIR) + "/scenarios/paper/example2_z00.toml --check --json", &rc);
  const host::Json jz = host::Json::parse(z00, nullptr, false);
  ASSERT_FALSE(jz.is_discarded()) << z00;
  EXPECT_EQ(jz["controller"], "z00");
  EXPECT_DOUBLE_EQ(jz["input_bound_Nm"].get<double>(), 34.0);
  // --json without --check is refused.
  HilSim(std::string(HIL_SOURCE_DIR) + "/scenarios/paper/example2_z00.toml --json --out /tmp/x",
         &rc);
  EXPECT_NE(rc, 0);
}

}  // namespace
}  // namespace hil::control
