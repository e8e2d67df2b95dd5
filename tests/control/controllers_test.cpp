// SP-SD (eqs. (4)–(6)), Z00 (eq. (15)) and PD + feedforward, one step at a
// time: the formulas by hand, the forward-Euler adaptation, input rejection,
// the Z00 projection, and a float instantiation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "common/control/pd_controller.hpp"
#include "common/control/spsd_controller.hpp"
#include "common/control/z00_controller.hpp"
#include "tests/support/paper_configs.hpp"

namespace hil::control {
namespace {

using hil::testing::Example2Plant;
using hil::testing::Example2Reference;
using hil::testing::Example2Spsd;
using hil::testing::Example2Z00;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(Regressor, HoldsAccelerationVelocityCoulombShapeAndRestoringShape) {
  const ReferenceSample<double> ref{1.2, -0.7, 3.4};
  const double beta = 2.5, x = 0.9;
  const model::RestoringForce<double> none{model::RestoringShape::kNone, 1.0};
  const model::RestoringForce<double> lin{model::RestoringShape::kLinear, 1.0};
  const model::RestoringForce<double> sine{model::RestoringShape::kSine, 1.0};
  const model::RestoringForce<double> sat{model::RestoringShape::kSaturating, 0.3};
  for (const auto& g : {none, lin, sine, sat}) {
    const Vec4<double> r = Regressor(g, beta, x, ref);
    EXPECT_EQ(r(0), 3.4);                     // ẍ_d
    EXPECT_EQ(r(1), -0.7);                    // ẋ_d
    EXPECT_EQ(r(2), std::tanh(beta * -0.7));  // tanh(β ẋ_d)
    EXPECT_EQ(r(3), g(x));                    // g(x), of the measured x
  }
  EXPECT_EQ(Regressor(none, beta, x, ref)(3), 0.0);
  EXPECT_EQ(Regressor(lin, beta, x, ref)(3), x);
  EXPECT_EQ(Regressor(sine, beta, x, ref)(3), std::sin(x));
  EXPECT_EQ(Regressor(sat, beta, x, ref)(3), std::tanh(x / 0.3));
}

SpsdConfig<double> StepConfig() {
  SpsdConfig<double> c = Example2Spsd();
  c.phi0 << 0.1, -0.2, 0.3, 0.4;
  return c;
}

TEST(SpsdController, ComputesControlLawByHand) {
  SpsdController<double> ctl(StepConfig());
  const Measurement<double> meas{1.3, 0.4};
  const ReferenceSample<double> ref{1.25, 0.9, -2.0};
  const auto out = ctl.Step(meas, ref, 1e-3);
  ASSERT_EQ(out.status, StepStatus::kOk);

  const double xbar = 1.3 - 1.25, vbar = 0.4 - 0.9;
  const double th[4] = {2 * std::tanh(0.1), 2 * std::tanh(-0.2), 2 * std::tanh(0.3),
                        2 * std::tanh(0.4)};
  const double x[4] = {-2.0, 0.9, std::tanh(1.0 * 0.9), std::sin(1.3)};
  const double u = -5 * std::tanh(15 * xbar) - 2 * std::tanh(5 * vbar) + x[0] * th[0] +
                   x[1] * th[1] + x[2] * th[2] + x[3] * th[3];
  EXPECT_NEAR(out.u_Nm, u, 1e-14);
  EXPECT_DOUBLE_EQ(out.position_error_rad, xbar);
  EXPECT_DOUBLE_EQ(out.velocity_error_rad_s, vbar);
  EXPECT_DOUBLE_EQ(out.position_term_Nm, 5 * std::tanh(15 * xbar));
  EXPECT_DOUBLE_EQ(out.velocity_term_Nm, 2 * std::tanh(5 * vbar));
  for (int j = 0; j < 4; ++j) {
    EXPECT_DOUBLE_EQ(out.theta_hat(j), th[j]) << j;
    EXPECT_DOUBLE_EQ(out.regressor(j), x[j]) << j;
  }
}

TEST(SpsdController, AdvancesEstimateByOneForwardEulerStepOfAdaptationLaw) {
  const SpsdConfig<double> c = StepConfig();
  SpsdController<double> ctl(c);
  const Measurement<double> meas{1.3, 0.4};
  const ReferenceSample<double> ref{1.25, 0.9, -2.0};
  const double dt = 2e-3;
  const auto out = ctl.Step(meas, ref, dt);
  // dφ̂/dt = −K_a Xᵀ (ẋ̄ + ε σ_1(K_1 x̄)).
  const double drive = (0.4 - 0.9) + 0.38 * 5 * std::tanh(15 * 0.05);
  for (int j = 0; j < 4; ++j) {
    const double expected = c.phi0(j) - dt * c.k_a(j) * out.regressor(j) * drive;
    EXPECT_NEAR(ctl.state().phi_hat(j), expected, 1e-15) << j;
  }
  // The θ̂ reported for this period is the one before the update...
  EXPECT_DOUBLE_EQ(out.theta_hat(0), 2 * std::tanh(0.1));
  // ... and the next period uses the updated one.
  EXPECT_DOUBLE_EQ(ctl.ThetaHat()(0), 2 * std::tanh(ctl.state().phi_hat(0)));
}

TEST(SpsdController, AdaptationSignRaisesEstimatesWhenLaggingBehindPositiveRegressor) {
  // Position and velocity below the reference (x̄ < 0, ẋ̄ < 0) with every X_j > 0:
  // the plant needs more torque, so every φ̂_j must grow.
  SpsdController<double> ctl(Example2Spsd());
  const Measurement<double> meas{0.5, 0.2};
  const ReferenceSample<double> ref{0.6, 0.5, 1.0};
  const auto out = ctl.Step(meas, ref, 1e-3);
  ASSERT_EQ(out.status, StepStatus::kOk);
  for (int j = 0; j < 4; ++j) {
    ASSERT_GT(out.regressor(j), 0.0);
    EXPECT_GT(ctl.state().phi_hat(j), 0.0) << j;
  }
  // And the reverse situation lowers them.
  SpsdController<double> ctl2(Example2Spsd());
  (void)ctl2.Step({0.7, 0.8}, ref, 1e-3);
  for (int j = 0; j < 4; ++j) EXPECT_LT(ctl2.state().phi_hat(j), 0.0) << j;
}

TEST(SpsdController, AdaptationStepMagnitudeScalesLinearlyWithDt) {
  const Measurement<double> meas{0.5, 0.2};
  const ReferenceSample<double> ref{0.6, 0.5, 1.0};
  SpsdController<double> a(Example2Spsd()), b(Example2Spsd());
  (void)a.Step(meas, ref, 1e-3);
  (void)b.Step(meas, ref, 4e-3);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(b.state().phi_hat(j), 4 * a.state().phi_hat(j), 1e-15);
}

TEST(SpsdController, RejectsNonFiniteMeasurementWithoutTouchingState) {
  SpsdController<double> ctl(StepConfig());
  const Vec4<double> before = ctl.state().phi_hat;
  const ReferenceSample<double> ref{1.0, 0.5, 0.1};
  for (double bad : {kNan, kInf, -kInf}) {
    for (const Measurement<double>& m : {Measurement<double>{bad, 0.0}, {0.0, bad}}) {
      const auto out = ctl.Step(m, ref, 1e-3);
      EXPECT_EQ(out.status, StepStatus::kRejectedInput);
      EXPECT_EQ(out.u_Nm, 0.0);
      EXPECT_EQ(ctl.state().phi_hat, before);
      EXPECT_EQ(out.theta_hat, ctl.ThetaHat());
    }
  }
}

TEST(SpsdController, RejectsNonFiniteReferenceWithoutTouchingState) {
  SpsdController<double> ctl(StepConfig());
  const Vec4<double> before = ctl.state().phi_hat;
  const Measurement<double> m{1.0, 0.0};
  for (double bad : {kNan, kInf}) {
    for (const ReferenceSample<double>& r :
         {ReferenceSample<double>{bad, 0, 0}, {0, bad, 0}, {0, 0, bad}}) {
      const auto out = ctl.Step(m, r, 1e-3);
      EXPECT_EQ(out.status, StepStatus::kRejectedInput);
      EXPECT_EQ(out.u_Nm, 0.0);
      EXPECT_EQ(ctl.state().phi_hat, before);
    }
  }
}

TEST(SpsdController, RejectsPeriodOutOfRangeWithoutTouchingState) {
  SpsdController<double> ctl(StepConfig());
  const Vec4<double> before = ctl.state().phi_hat;
  const Measurement<double> m{1.0, 0.3};
  const ReferenceSample<double> r{0.5, 0.1, 0.2};
  for (double dt : {0.0, -1e-3, 0.5e-6, 0.051, 1.0, kNan, kInf}) {
    const auto out = ctl.Step(m, r, dt);
    EXPECT_EQ(out.status, StepStatus::kRejectedInput) << dt;
    EXPECT_EQ(out.u_Nm, 0.0);
    EXPECT_EQ(ctl.state().phi_hat, before) << dt;
  }
  // The limits themselves are accepted.
  EXPECT_EQ(ctl.Step(m, r, kMinPeriodS).status, StepStatus::kOk);
  EXPECT_EQ(ctl.Step(m, r, kMaxPeriodS).status, StepStatus::kOk);
}

// StepAtPeriod (what ControlLaw runs each period: the period checked once, at
// SetPeriod) gives Step(meas, ref, period)'s bits, with every σ M·tanh (the
// hoisted shape test) and with one σ of another shape, in double and float.
template <typename S>
void ExpectStepAtPeriodIsStepAtThatPeriod(SpsdConfig<double> cd) {
  const double period_s = 1e-4;
  SpsdController<S> a(cd.Cast<S>());
  SpsdController<S> b(cd.Cast<S>());
  a.SetPeriod(period_s);
  b.SetPeriod(period_s);
  const S dt = static_cast<S>(period_s);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 3000; ++i) {
    const Measurement<S> m{static_cast<S>(u(rng)), static_cast<S>(u(rng))};
    const ReferenceSample<S> r{static_cast<S>(u(rng)), static_cast<S>(u(rng)),
                               static_cast<S>(u(rng))};
    const auto oa = a.StepAtPeriod(m, r);
    const auto ob = b.Step(m, r, dt);
    ASSERT_EQ(oa.status, StepStatus::kOk);
    ASSERT_EQ(oa.u_Nm, ob.u_Nm) << i;
    ASSERT_EQ(oa.theta_hat, ob.theta_hat) << i;
    ASSERT_EQ(a.state().phi_hat, b.state().phi_hat) << i;
  }
}

TEST(SpsdController, StepAtPeriodIsStepAtTheConfiguredPeriodBitForBit) {
  ExpectStepAtPeriodIsStepAtThatPeriod<double>(StepConfig());
  ExpectStepAtPeriodIsStepAtThatPeriod<float>(StepConfig());
  SpsdConfig<double> mixed = StepConfig();  // one σ linear-tanh: the general path
  mixed.sigma_a[2] = Saturation<double>{SaturationShape::kLinearTanh, 2.0, 0.4};
  ExpectStepAtPeriodIsStepAtThatPeriod<double>(mixed);
  ExpectStepAtPeriodIsStepAtThatPeriod<float>(mixed);
  SpsdConfig<double> sigma1_linear = StepConfig();
  sigma1_linear.sigma1 = Saturation<double>{SaturationShape::kLinearTanh, 5.0, 0.5};
  ExpectStepAtPeriodIsStepAtThatPeriod<float>(sigma1_linear);
}

TEST(SpsdController, StepAtPeriodRejectsNonFiniteInputsAndABadPeriod) {
  SpsdController<float> ctl(StepConfig().Cast<float>());
  ctl.SetPeriod(1e-3);
  const Vec4<float> before = ctl.state().phi_hat;
  constexpr float kFloatNan = std::numeric_limits<float>::quiet_NaN();
  constexpr float kFloatInf = std::numeric_limits<float>::infinity();
  constexpr float kFloatMax = std::numeric_limits<float>::max();
  for (float bad : {kFloatNan, kFloatInf, -kFloatInf}) {
    for (const Measurement<float>& m : {Measurement<float>{bad, 0.0F}, {0.0F, bad}}) {
      EXPECT_EQ(ctl.StepAtPeriod(m, {0.5F, 0.1F, 0.2F}).status, StepStatus::kRejectedInput);
    }
    for (const ReferenceSample<float>& r :
         {ReferenceSample<float>{bad, 0, 0}, {0, bad, 0}, {0, 0, bad}}) {
      const auto out = ctl.StepAtPeriod({1.0F, 0.0F}, r);
      EXPECT_EQ(out.status, StepStatus::kRejectedInput);
      EXPECT_EQ(out.u_Nm, 0.0F);
    }
  }
  // An error that overflows float (finite terms) is rejected too.
  EXPECT_EQ(ctl.StepAtPeriod({kFloatMax, 0.0F}, {-kFloatMax, 0, 0}).status,
            StepStatus::kRejectedInput);
  EXPECT_EQ(ctl.state().phi_hat, before);
  // The period is checked once, at SetPeriod: outside [1 µs, 50 ms] every step is rejected.
  for (double period_s : {0.0, 0.5e-6, 0.051, kNan}) {
    ctl.SetPeriod(period_s);
    EXPECT_EQ(ctl.StepAtPeriod({1.0F, 0.3F}, {0.5F, 0.1F, 0.2F}).status,
              StepStatus::kRejectedInput)
        << period_s;
    EXPECT_EQ(ctl.state().phi_hat, before);
  }
  ctl.SetPeriod(kMaxPeriodS);
  EXPECT_EQ(ctl.StepAtPeriod({1.0F, 0.3F}, {0.5F, 0.1F, 0.2F}).status, StepStatus::kOk);
}

TEST(SpsdController, CommandStaysWithinInputBoundForAnyEstimate) {
  // |u| ≤ M_1 + M_2 + Σ|X_j| M_aj whatever φ̂ is (the "Bounded Input" part).
  SpsdConfig<double> c = Example2Spsd();
  c.phi0 << 1e6, -1e6, 1e6, -1e6;
  SpsdController<double> ctl(c);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-50, 50);
  for (int i = 0; i < 1000; ++i) {
    const ReferenceSample<double> r{d(rng), d(rng) / 10, d(rng) / 10};
    const auto out = ctl.Step({d(rng), d(rng)}, r, 1e-3);
    const double bound = 5 + 2 +
                         2 * (std::fabs(out.regressor(0)) + std::fabs(out.regressor(1)) +
                              std::fabs(out.regressor(2)) + std::fabs(out.regressor(3)));
    ASSERT_LE(std::fabs(out.u_Nm), bound * (1 + 1e-12));
  }
}

TEST(SpsdController, ResetRestoresInitialEstimate) {
  SpsdController<double> ctl(StepConfig());
  (void)ctl.Step({0.5, 0.2}, {0.6, 0.5, 1.0}, 1e-3);
  ASSERT_NE(ctl.state().phi_hat, StepConfig().phi0);
  ctl.Reset();
  EXPECT_EQ(ctl.state().phi_hat, StepConfig().phi0);
}

TEST(Z00Controller, ComputesControlLawAndAdaptationByHand) {
  Z00Config<double> c = Example2Z00();
  c.phi0 = 0.3;
  Z00Controller<double> ctl(c);
  const double x = 0.4, v = 1.1, xd = 0.6, dt = 1e-3;
  const auto out = ctl.Step({x, v}, {xd, 7.0, 9.0}, dt);
  ASSERT_EQ(out.status, StepStatus::kOk);
  const double y = std::tanh(1.0 * v);
  // τ = Y φ̂ − K_1 tanh(x̄) − K_2 tanh(ẋ): absolute velocity, reference velocity unused.
  EXPECT_NEAR(out.u_Nm, y * 0.3 - 30 * std::tanh(x - xd) - 3 * std::tanh(v), 1e-14);
  EXPECT_DOUBLE_EQ(out.regressor, y);
  const double omega = -20 * y * (v + 0.5 * std::tanh(x - xd));
  EXPECT_NEAR(ctl.state().phi_hat, std::clamp(0.3 + dt * omega, 0.0, 1.0), 1e-15);
}

TEST(Z00Controller, ProjectionKeepsEstimateInsideZeroToBound) {
  Z00Controller<double> ctl(Example2Z00());
  const double b = Example2Z00().phi_max;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-5, 5);
  bool hit_top = false, hit_bottom = false;
  for (int i = 0; i < 200000; ++i) {
    // Phases that push φ̂ up (ẋ > 0 small, x̄ very negative: Ω > 0) and down.
    const int phase = (i / 5000) % 3;
    Measurement<double> m{d(rng), d(rng)};
    ReferenceSample<double> r{d(rng), d(rng), d(rng)};
    if (phase == 0) m = {-10.0, 0.1}, r = {0.0, 0.0, 0.0};
    if (phase == 1) m = {0.0, 3.0}, r = {0.0, 0.0, 0.0};
    (void)ctl.Step(m, r, 0.01);
    const double p = ctl.state().phi_hat;
    ASSERT_GE(p, 0.0);
    ASSERT_LE(p, b);
    hit_top |= p == b;
    hit_bottom |= p == 0.0;
  }
  EXPECT_TRUE(hit_top);
  EXPECT_TRUE(hit_bottom);
}

TEST(Z00Controller, RejectsNonFiniteInputsAndBadPeriodWithoutTouchingState) {
  Z00Config<double> c = Example2Z00();
  c.phi0 = 0.25;
  Z00Controller<double> ctl(c);
  const ReferenceSample<double> r{0.5, 0.1, 0.2};
  for (const Measurement<double>& m : {Measurement<double>{kNan, 0.0}, {0.0, kInf}}) {
    const auto out = ctl.Step(m, r, 1e-3);
    EXPECT_EQ(out.status, StepStatus::kRejectedInput);
    EXPECT_EQ(out.u_Nm, 0.0);
    EXPECT_EQ(ctl.state().phi_hat, 0.25);
  }
  EXPECT_EQ(ctl.Step({0.0, 0.0}, {kNan, 0.0, 0.0}, 1e-3).status, StepStatus::kRejectedInput);
  for (double dt : {0.0, 1e-7, 0.06, kNan}) {
    EXPECT_EQ(ctl.Step({0.1, 0.2}, r, dt).status, StepStatus::kRejectedInput) << dt;
    EXPECT_EQ(ctl.state().phi_hat, 0.25);
  }
}

TEST(PdController, ComputesSaturatedPdPlusFeedforwardByHand) {
  const auto p = Example2Plant();
  PdController<double> pd(hil::testing::ExactPd(p, 15.0, 5.0));
  const auto out = pd.Step({1.3, 0.4}, {1.25, 0.9, -2.0}, 1e-3);
  const double u = -5 * std::tanh(15 * 0.05) - 2 * std::tanh(5 * -0.5) + -2.0 * p.inertia_kg_m2 +
                   0.9 * p.viscous_Nm_s_rad + std::tanh(0.9) * p.coulomb_Nm +
                   std::sin(1.3) * p.alpha_Nm;
  EXPECT_NEAR(out.u_Nm, u, 1e-14);
  EXPECT_EQ(pd.Step({kNan, 0.0}, {0, 0, 0}, 1e-3).status, StepStatus::kRejectedInput);
}

TEST(PdController, WithExactParametersAndNoFaultTracksReference) {
  // Pendulum of Example 2, Δ = 1, 1 kHz, PD with the true θ as feedforward:
  // the error dynamics are m ẍ̄ + f_v ẋ̄ + f_c σ̄_T = −σ_1 − σ_2, which converge.
  const auto p = Example2Plant();
  // Eq. (1) straight from common/model (u held over the period, RK4): the
  // law's tests use the law's library only, not the plant emulator.
  model::PlantState s{};
  PdController<double> pd(hil::testing::ExactPd(p, 15.0, 5.0));
  const auto ref = Example2Reference();
  double sum_sq = 0, max_after = 0;
  int n = 0;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * 1e-3;
    const auto r = ref.At(t);
    const auto out = pd.Step({s.position_rad, s.velocity_rad_s}, r, 1e-3);
    const model::PlantState sampled = s;
    s = model::IntegrateSegment(p, s, model::ActuatorOutput(1.0, out.u_Nm, p.torque_limit_Nm),
                                1e-3, 2.5e-4);
    if (t >= 5.0) {
      const double e = sampled.position_rad - r.position_rad;
      sum_sq += e * e;
      max_after = std::fmax(max_after, std::fabs(e));
      ++n;
    }
  }
  const double rms = std::sqrt(sum_sq / n);
  // Measured: RMS ≈ 1e-4 rad class; the bound leaves an order of magnitude.
  EXPECT_LT(rms, 2e-3) << "rms after 5 s " << rms;
  EXPECT_LT(max_after, 5e-3) << max_after;
  RecordProperty("pd_rms_after_5s_rad", std::to_string(rms));
}

TEST(SpsdController, FloatInstantiationMatchesDoubleStep) {
  const SpsdConfig<double> cd = StepConfig();
  SpsdController<double> d(cd);
  SpsdController<float> f(cd.Cast<float>());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 2000; ++i) {
    const double x = u(rng), v = u(rng), xd = u(rng), vd = u(rng), ad = u(rng);
    const auto od = d.Step({x, v}, {xd, vd, ad}, 1e-3);
    const auto of =
        f.Step({static_cast<float>(x), static_cast<float>(v)},
               {static_cast<float>(xd), static_cast<float>(vd), static_cast<float>(ad)}, 1e-3F);
    ASSERT_EQ(of.status, StepStatus::kOk);
    ASSERT_NEAR(static_cast<double>(of.u_Nm), od.u_Nm, 1e-4) << i;
    for (int j = 0; j < 4; ++j) {
      ASSERT_NEAR(static_cast<double>(f.state().phi_hat(j)), d.state().phi_hat(j), 1e-4);
    }
  }
  // Float rejects non-finite input the same way.
  const auto bad = f.Step({std::numeric_limits<float>::quiet_NaN(), 0.0F}, {0, 0, 0}, 1e-3F);
  EXPECT_EQ(bad.status, StepStatus::kRejectedInput);
}

TEST(Z00Controller, FloatInstantiationMatchesDoubleStep) {
  Z00Controller<double> d(Example2Z00());
  Z00Controller<float> f(Example2Z00().Cast<float>());
  for (int i = 0; i < 2000; ++i) {
    const double x = std::sin(0.01 * i), v = std::cos(0.013 * i);
    const auto od = d.Step({x, v}, {0.3, 0.0, 0.0}, 1e-3);
    const auto of =
        f.Step({static_cast<float>(x), static_cast<float>(v)}, {0.3F, 0.0F, 0.0F}, 1e-3F);
    ASSERT_NEAR(static_cast<double>(of.u_Nm), od.u_Nm, 1e-4) << i;
  }
}

}  // namespace
}  // namespace hil::control
