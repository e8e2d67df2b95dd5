// Latency compensation (common/control/latency_predictor.hpp, control_law.hpp):
// the kinematic prediction is exact on a constant-acceleration motion, keeps
// the previous acceleration across a skipped sample, works in float and
// fixed point, and the law with compensation off ignores SetLatency.
#include "common/control/latency_predictor.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "common/control/control_law.hpp"
#include "common/fixed/fixed_scalar_math.hpp"

namespace hil::control {
namespace {

constexpr double kT = 1e-3;  // [s]

// x(t) = x0 + v0 t + a t²/2 sampled at k·T.
Measurement<double> Motion(uint32_t k, double a = 40.0) {
  const double t = k * kT;
  return {0.3 + 1.5 * t + 0.5 * a * t * t, 1.5 + a * t};
}

TEST(KinematicPredictor, ExactOnConstantAcceleration) {
  KinematicPredictor<double> p;
  p.SetPeriod(kT);
  (void)p.Predict(0, Motion(0), 0.0);
  const double L = 0.8e-3;
  for (uint32_t k = 1; k < 50; ++k) {
    const Measurement<double> got = p.Predict(k, Motion(k), L);
    const double t = k * kT + L;
    EXPECT_NEAR(got.position_rad, 0.3 + 1.5 * t + 0.5 * 40.0 * t * t, 1e-12) << k;
    EXPECT_NEAR(got.velocity_rad_s, 1.5 + 40.0 * t, 1e-9) << k;
  }
}

TEST(KinematicPredictor, FirstSampleAndSkippedSampleUseNoNewAcceleration) {
  KinematicPredictor<double> p;
  p.SetPeriod(kT);
  const Measurement<double> first = p.Predict(0, Motion(0), 1e-3);
  EXPECT_DOUBLE_EQ(first.velocity_rad_s, Motion(0).velocity_rad_s);  // no ẍ yet
  (void)p.Predict(1, Motion(1), 1e-3);
  EXPECT_NEAR(p.acceleration_rad_s2(), 40.0, 1e-6);
  // Sample 2 lost; sample 3 with another acceleration: ẍ kept, not Δẋ/T over 2 T.
  (void)p.Predict(3, Motion(3, -100.0), 1e-3);
  EXPECT_NEAR(p.acceleration_rad_s2(), 40.0, 1e-6);
}

template <typename S>
double PredictedPosition() {
  KinematicPredictor<S> p;
  p.SetPeriod(kT);
  const auto cast = [](const Measurement<double>& m) {
    return Measurement<S>{math::FromDouble<S>(m.position_rad), math::FromDouble<S>(m.velocity_rad_s)};
  };
  (void)p.Predict(0, cast(Motion(0)), math::FromDouble<S>(0.7e-3));
  return math::ToDouble(p.Predict(1, cast(Motion(1)), math::FromDouble<S>(0.7e-3)).position_rad);
}

TEST(KinematicPredictor, FloatAndFixedPointAgreeWithDouble) {
  const double d = PredictedPosition<double>();
  EXPECT_NEAR(PredictedPosition<float>(), d, 1e-6);
  EXPECT_NEAR(PredictedPosition<fixed::ControlFixed>(), d, 1e-4);  // Q16: LSB 1.5e-5
}

ControlLawConfig LawConfig(LatencyCompensation c, double latency_s) {
  ControlLawConfig l;
  l.kind = ControllerKind::kPd;
  l.pd.k1 = 10.0;
  l.pd.k2 = 1.0;
  l.pd.sigma1 = Saturation<double>{SaturationShape::kTanh, 5.0, 0.5};
  l.pd.sigma2 = Saturation<double>{SaturationShape::kTanh, 2.0, 0.5};
  l.reference.shape = model::ReferenceShape::kSinusoid;
  l.reference.amplitude_rad = 1.0;
  l.reference.angular_frequency_rad_s = 2.0;
  l.period_s = kT;
  l.compensation = c;
  l.compensation_latency_s = latency_s;
  return l;
}

TEST(ControlLawCompensation, OffIgnoresSetLatencyOnIsAStateAndReferenceShift) {
  ControlLaw<double> off(LawConfig(LatencyCompensation::kOff, 0.0));
  ControlLaw<double> off_told(LawConfig(LatencyCompensation::kOff, 0.0));
  off_told.SetLatency(0.9e-3);
  ControlLaw<double> on(LawConfig(LatencyCompensation::kFixed, 0.9e-3));
  bool differs = false;
  for (uint32_t k = 0; k < 20; ++k) {
    const Measurement<double> m = Motion(k);
    const ControlLawOutput a = off.Compute(k, m.position_rad, m.velocity_rad_s);
    const ControlLawOutput b = off_told.Compute(k, m.position_rad, m.velocity_rad_s);
    const ControlLawOutput c = on.Compute(k, m.position_rad, m.velocity_rad_s);
    EXPECT_EQ(a.u_Nm, b.u_Nm) << k;  // bit-identical: off is off
    EXPECT_DOUBLE_EQ(c.reference_rad, 1.0 * std::sin(2.0 * (k * kT + 0.9e-3)) + 0.0) << k;
    differs = differs || c.u_Nm != a.u_Nm;
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace hil::control
