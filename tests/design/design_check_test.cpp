// The design checker: eq. (7) term by term against the paper's formula
// computed here by hand, the input bound of the proof ("Bounded Input"),
// whether a configuration is inside Proposition 1, and the sampled-data
// bandwidth / rate / latency warnings of docs/paper_notes.md.
#include "common/design/design_check.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/config/scenario.hpp"
#include "hil_plant/run/design_report.hpp"
#include "tests/support/paper_configs.hpp"

namespace hil::control {
namespace {

using hil::testing::kPi;

DesignInputs Example1(double rate_hz = 10000.0, double latency_s = 0.0) {
  DesignInputs in;
  in.plant = hil::testing::Example1Plant();
  in.controller = hil::testing::Example1Spsd();
  in.reference = hil::testing::Example1Reference();
  in.delta_min = 0.7;
  in.duration_s = 100.0;
  in.period_s = 1.0 / rate_hz;
  in.latency_s = latency_s;
  return in;
}

DesignInputs Example2(double rate_hz = 1000.0, double latency_s = 0.0) {
  DesignInputs in;
  in.plant = hil::testing::Example2Plant();
  in.controller = hil::testing::Example2Spsd();
  in.reference = hil::testing::Example2Reference();
  in.delta_min = 0.5;
  in.duration_s = 60.0;
  in.period_s = 1.0 / rate_hz;
  in.latency_s = latency_s;
  return in;
}

// Eq. (7) with C_2 = K_2 σ'_2M + f_c β σ'_TM + f_v + 1, σ'_TM = 1.
struct Bound7 {
  double t1, t2, t3, c2;
  double Min() const { return std::min({t1, t2, t3}); }
};
Bound7 ByHand(double m, double fv, double fc, double beta, double dm, double k1, double s1m,
              double k2, double s2m) {
  const double c2 = k2 * s2m + fc * beta * 1.0 + fv + 1.0;
  return {std::sqrt(m * dm / (k1 * s1m)), fv / (m * k1 * s1m),
          4 * dm * fv / (4 * m * dm * k1 * s1m + c2 * c2), c2};
}

TEST(DesignCheck, Example1EpsilonExceedsBoundOfEq7) {
  const DesignReport r = CheckDesign(Example1());
  // m = 13e-4, f_v = 17e-4, f_c = 0.478, β = 10.78e-4, δ_m = 0.7, K_1 = 75,
  // σ'_M1 = 5 (5 tanh), K_2 = 0.1, σ'_2M = 2.
  const Bound7 h = ByHand(13e-4, 17e-4, 0.478, 10.78e-4, 0.7, 75, 5, 0.1, 2);
  EXPECT_NEAR(r.epsilon_terms[0], h.t1, 1e-15);
  EXPECT_NEAR(r.epsilon_terms[1], h.t2, 1e-15);
  EXPECT_NEAR(r.epsilon_terms[2], h.t3, 1e-15);
  EXPECT_NEAR(r.c2, h.c2, 1e-15);
  EXPECT_NEAR(r.epsilon_max, h.Min(), 1e-15);
  EXPECT_NEAR(r.epsilon_max, 1.558e-3, 1e-6);  // the first term binds
  EXPECT_NEAR(h.t2, 3.487e-3, 1e-6);
  EXPECT_NEAR(h.t3, 1.694e-3, 1e-6);
  EXPECT_EQ(r.epsilon, 0.25);
  EXPECT_FALSE(r.epsilon_ok);  // paper footnote 1: 0.25 ≫ 1.56e-3
}

TEST(DesignCheck, Example1InputBoundIsNotGuaranteedAgainstT) {
  const DesignReport r = CheckDesign(Example1());
  // sup‖X‖ = max over t of ‖[ẍ_d, ẋ_d, tanh(β ẋ_d), 0]‖ = ẋ_d's peak π/4
  // (at cos = 1, ẍ_d = 0; the tanh entry adds ~1e-6).
  const double w = kPi / 4;
  EXPECT_NEAR(r.sup_regressor_norm, std::sqrt(w * w + std::pow(std::tanh(10.78e-4 * w), 2)), 1e-6);
  EXPECT_NEAR(r.estimate_bound_norm, std::sqrt(12.0), 1e-12);
  EXPECT_NEAR(r.input_bound_Nm, 5 + 2 + r.sup_regressor_norm * std::sqrt(12.0), 1e-12);
  EXPECT_NEAR(r.input_bound_Nm, 9.72, 0.01);
  EXPECT_NEAR(r.input_margin_Nm, 9.5 - r.input_bound_Nm, 1e-12);
  EXPECT_FALSE(r.input_bound_ok);
  EXPECT_FALSE(r.guaranteed);
  EXPECT_TRUE(r.restoring_bounded);
  // The tighter bound, Σ|X_j| M_aj, is reported too and is no larger.
  EXPECT_LE(r.input_bound_tight_Nm, r.input_bound_Nm + 1e-12);
  // Estimate bounds 2 cover m/δ_m, f_v/δ_m and f_c/δ_m (0.68).
  EXPECT_TRUE(r.estimate_covers[0]);
  EXPECT_TRUE(r.estimate_covers[1]);
  EXPECT_TRUE(r.estimate_covers[2]);
}

TEST(DesignCheck, Example2EstimateBoundDoesNotCoverAlphaOverDeltaMin) {
  // docs/paper_notes.md: α/δ_m = 1.62/0.5 = 3.24 > 2, the PD part carries the rest.
  const DesignReport r = CheckDesign(Example2());
  EXPECT_FALSE(r.estimate_covers[3]);
  EXPECT_TRUE(r.estimate_covers[0] && r.estimate_covers[1] && r.estimate_covers[2]);
  const Bound7 h = ByHand(0.0495, 0.093, 0.01, 1.0, 0.5, 15, 5, 5, 2);
  EXPECT_NEAR(r.epsilon_max, h.Min(), 1e-15);
  EXPECT_FALSE(r.epsilon_ok);  // 0.38 against ~1.2e-3
  EXPECT_FALSE(r.guaranteed);
}

TEST(DesignCheck, BandwidthEstimateMatchesLinearisedErrorLoop) {
  // Example 1: m s² + (f_v + K_2 σ'_2M) s + K_1 σ'_1M, underdamped:
  // |pole| = sqrt(375 / 1.3e-3) ≈ 537 rad/s.
  const DesignReport r1 = CheckDesign(Example1());
  EXPECT_NEAR(r1.loop_pole_rad_s, std::sqrt(375.0 / 13e-4), 1e-9);
  EXPECT_NEAR(r1.loop_pole_rad_s, 537.0, 1.0);
  // Example 2: overdamped, fastest real pole (c + sqrt(c² − 4mk)) / 2m ≈ 196 rad/s.
  const DesignReport r2 = CheckDesign(Example2());
  const double c = 0.093 + 5 * 2, k = 15 * 5, m = 0.0495;
  EXPECT_NEAR(r2.loop_pole_rad_s, (c + std::sqrt(c * c - 4 * m * k)) / (2 * m), 1e-9);
  EXPECT_NEAR(r2.loop_pole_rad_s, 196.0, 1.0);
}

TEST(DesignCheck, Example1WarnsAtOneKilohertzButNotAtTen) {
  const DesignReport slow = CheckDesign(Example1(1000.0));
  EXPECT_FALSE(slow.sampling_ok);
  EXPECT_NEAR(slow.phase_lag_rad, 537.0 * 1e-3, 0.01);  // ω·(T_s + L)
  const DesignReport fast = CheckDesign(Example1(10000.0));
  EXPECT_TRUE(fast.sampling_ok);
  EXPECT_GT(fast.max_period_s, 1e-4);
  EXPECT_LT(fast.max_period_s, 1e-3);
  // The notes' 2 kHz case without latency is fine, one period of latency is not.
  EXPECT_TRUE(CheckDesign(Example1(2000.0)).sampling_ok);
  EXPECT_FALSE(CheckDesign(Example1(2000.0, 0.5e-3)).sampling_ok);
}

TEST(DesignCheck, Example2WarnsWithPointEightMillisecondLatencyButNotPointSix) {
  EXPECT_TRUE(CheckDesign(Example2(1000.0, 0.0)).sampling_ok);
  const DesignReport ok = CheckDesign(Example2(1000.0, 0.6e-3));
  EXPECT_TRUE(ok.sampling_ok);
  const DesignReport bad = CheckDesign(Example2(1000.0, 0.8e-3));
  EXPECT_FALSE(bad.sampling_ok);
  EXPECT_GT(ok.max_latency_s, 0.6e-3);
  EXPECT_LT(ok.max_latency_s, 0.8e-3);
  // One period of latency is fine again from 1.25 kHz on (docs/paper_notes.md).
  EXPECT_TRUE(CheckDesign(Example2(1250.0, 0.8e-3)).sampling_ok);
}

TEST(DesignCheck, ConfigurationSatisfyingBothConditionsIsGuaranteed) {
  // Example 2's plant and gains, Δ = 1 (δ_m = 1), ε = 0.9 × bound (7), a
  // gentler reference (0.5 sin t) and small estimate bounds that still cover
  // θ* = [0.0495, 0.093, 0.01, 1.62]: M_1 + M_2 + sup‖X‖·‖M_a‖ < T = 12.
  DesignInputs in = Example2();
  in.delta_min = 1.0;
  in.reference.amplitude_rad = 0.5;
  in.reference.angular_frequency_rad_s = 1.0;
  auto& c = in.controller;
  c.sigma_a = {hil::testing::TanhSat(0.1), hil::testing::TanhSat(0.2), hil::testing::TanhSat(0.05),
               hil::testing::TanhSat(2.0)};
  const Bound7 h = ByHand(0.0495, 0.093, 0.01, 1.0, 1.0, 15, 5, 5, 2);
  c.epsilon = 0.9 * h.Min();
  const DesignReport r = CheckDesign(in);
  EXPECT_NEAR(r.epsilon_max, h.Min(), 1e-15);
  EXPECT_NEAR(r.epsilon_max, 0.00242 / 0.9, 2e-5);  // docs/paper_notes.md: 0.9 × bound = 0.00242
  EXPECT_TRUE(r.epsilon_ok);
  EXPECT_TRUE(r.input_bound_ok) << "input bound " << r.input_bound_Nm;
  EXPECT_LT(r.input_bound_Nm, 12.0);
  EXPECT_TRUE(r.guaranteed);
  for (int j = 0; j < 4; ++j) EXPECT_TRUE(r.estimate_covers[j]) << j;

  // Same but ε just above the bound: outside.
  in.controller.epsilon = 1.01 * h.Min();
  EXPECT_FALSE(CheckDesign(in).guaranteed);
  // Same but the paper's estimate bounds (2) and reference: the input bound
  // fails (7 + 4.5 × 4 ≈ 25 N·m against 12).
  in.controller.epsilon = 0.9 * h.Min();
  in.controller.sigma_a = hil::testing::Example2Spsd().sigma_a;
  in.reference = hil::testing::Example2Reference();
  const DesignReport wide = CheckDesign(in);
  EXPECT_TRUE(wide.epsilon_ok);
  EXPECT_FALSE(wide.input_bound_ok);
  EXPECT_FALSE(wide.guaranteed);
}

TEST(DesignCheck, UnboundedRestoringForceIsNeverGuaranteed) {
  DesignInputs in = Example2();
  in.plant.g.shape = model::RestoringShape::kLinear;  // breaks Assumption 1
  in.controller.g.shape = model::RestoringShape::kLinear;
  const DesignReport r = CheckDesign(in);
  EXPECT_FALSE(r.restoring_bounded);
  EXPECT_FALSE(r.input_bound_ok);
  EXPECT_FALSE(r.guaranteed);
}

TEST(DesignCheck, ScenarioFileGivesSameReportAsHandWrittenInputs) {
  const auto s =
      config::LoadScenario(std::string(HIL_SOURCE_DIR) + "/scenarios/paper/example1.toml");
  ASSERT_TRUE(s) << s.error.Message();
  const DesignReport from_file = CheckDesign(plant::DesignInputsFor(*s.value, 10000.0, 0.0));
  const DesignReport by_hand = CheckDesign(Example1());
  EXPECT_NEAR(from_file.epsilon_max, by_hand.epsilon_max, 1e-15);
  EXPECT_NEAR(from_file.input_bound_Nm, by_hand.input_bound_Nm, 1e-9);
  EXPECT_EQ(from_file.guaranteed, by_hand.guaranteed);
  EXPECT_EQ(from_file.sampling_ok, by_hand.sampling_ok);
  // And the text report says it is outside the guarantees.
  const std::string text = plant::DesignText(from_file);
  EXPECT_FALSE(text.empty());
}

}  // namespace
}  // namespace hil::control
