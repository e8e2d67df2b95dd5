// The law's reference at t_k = k·T_s (+ L) (common/control/reference_sampler.hpp):
// double as ReferenceTrajectory<double>::At, bit for bit; float's sinusoid
// from the integer phase of k, close to double over 10^6 periods (closer
// than float time), a function of k alone (any order, any new sampler), and
// shifted by the compensation latency; other shapes through float time.
#include "common/control/reference_sampler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>

#include "tests/support/paper_configs.hpp"

namespace hil::control {
namespace {

using hil::testing::Example1Reference;  // x_d = π/4 + sin(π t / 4)

TEST(ReferenceSampler, DoubleIsTheTrajectoryAtStepTimesPeriodBitForBit) {
  const model::ReferenceTrajectory<double> r = Example1Reference();
  const ReferenceSampler<double> s(r, 1e-4, false, 0.0);
  const ReferenceSampler<double> compensated(r, 1e-4, true, 3e-4);
  for (uint32_t k : {0U, 1U, 777U, 123456U, 1000000U}) {
    const ReferenceSample<double> a = s.At(k), b = r.At(static_cast<double>(k) * 1e-4);
    EXPECT_EQ(a.position_rad, b.position_rad);
    EXPECT_EQ(a.velocity_rad_s, b.velocity_rad_s);
    EXPECT_EQ(a.acceleration_rad_s2, b.acceleration_rad_s2);
    EXPECT_EQ(compensated.At(k).position_rad, r.At(static_cast<double>(k) * 1e-4 + 3e-4).position_rad);
  }
}

// Example 1 at 10 kHz over its 100 s: the float sampler within 3e-7 of the
// double trajectory in x_d, ẋ_d and ẍ_d (float time would lose up to ω·ulp(t)
// ~ 4e-6 rad by t = 100 s; measured here: float time's worst is printed too).
TEST(ReferenceSampler, FloatSinusoidStaysWithinAFewUlpOfDoubleOverOneMillionPeriods) {
  const model::ReferenceTrajectory<double> r = Example1Reference();
  const ReferenceSampler<float> s(r, 1e-4, false, 0.0);
  const model::ReferenceTrajectory<float> rf = r.Cast<float>();
  double worst_p = 0, worst_v = 0, worst_a = 0, worst_float_time = 0;
  for (uint32_t k = 0; k <= 1000000; ++k) {
    const ReferenceSample<double> want = r.At(static_cast<double>(k) * 1e-4);
    const ReferenceSample<float> got = s.At(k);
    worst_p = std::fmax(worst_p, std::fabs(static_cast<double>(got.position_rad) - want.position_rad));
    worst_v = std::fmax(worst_v, std::fabs(static_cast<double>(got.velocity_rad_s) - want.velocity_rad_s));
    worst_a = std::fmax(worst_a, std::fabs(static_cast<double>(got.acceleration_rad_s2) -
                                           want.acceleration_rad_s2));
    const float t = static_cast<float>(k) * 1e-4F;  // the float-time route, for comparison
    worst_float_time = std::fmax(
        worst_float_time, std::fabs(static_cast<double>(rf.At(t).position_rad) - want.position_rad));
  }
  std::printf("  x_d: integer phase %.3g rad, float time %.3g rad; v %.3g, a %.3g\n", worst_p,
              worst_float_time, worst_v, worst_a);
  EXPECT_LT(worst_p, 3e-7);
  EXPECT_LT(worst_v, 3e-7);
  EXPECT_LT(worst_a, 3e-7);
  EXPECT_LT(worst_p, worst_float_time);
}

TEST(ReferenceSampler, FloatSinusoidIsAFunctionOfTheStepAlone) {
  model::ReferenceTrajectory<double> r = Example1Reference();
  r.phase_rad = -2.5;
  r.angular_frequency_rad_s = -40.0;  // negative ω and φ: the fractions wrap
  const ReferenceSampler<float> a(r, 1e-3, false, 0.0);
  const ReferenceSampler<float> b(r, 1e-3, false, 0.0);
  const float at3 = b.At(3).position_rad;  // b asked first, a after other steps
  for (uint32_t k : {4000000000U, 3U, 0U, 1U << 31, 999999U, 3U}) {
    const ReferenceSample<float> x = a.At(k), y = b.At(k);
    EXPECT_EQ(x.position_rad, y.position_rad) << k;
    EXPECT_EQ(x.velocity_rad_s, y.velocity_rad_s) << k;
    const double want = r.At(static_cast<double>(k) * 1e-3).position_rad;
    EXPECT_NEAR(static_cast<double>(x.position_rad), want, 1e-6) << k;
  }
  EXPECT_EQ(a.At(3).position_rad, at3);
}

TEST(ReferenceSampler, FloatCompensationShiftsThePhaseByOmegaTimesLatency) {
  const model::ReferenceTrajectory<double> r = Example1Reference();
  ReferenceSampler<float> on(r, 1e-3, true, 0.0);
  ReferenceSampler<float> off(r, 1e-3, false, 0.0);
  on.SetLatency(0.9e-3);
  off.SetLatency(0.9e-3);  // no effect without compensation
  for (uint32_t k : {0U, 10U, 12345U}) {
    const double t = static_cast<double>(k) * 1e-3;
    EXPECT_NEAR(static_cast<double>(on.At(k).position_rad), r.At(t + 0.9e-3).position_rad, 3e-7);
    EXPECT_NEAR(static_cast<double>(off.At(k).position_rad), r.At(t).position_rad, 3e-7);
  }
}

TEST(ReferenceSampler, FloatMinimumJerkGoesThroughFloatTime) {
  model::ReferenceTrajectory<double> r;
  r.shape = model::ReferenceShape::kMinimumJerk;
  r.start_rad = 0.2;
  r.goal_rad = 1.4;
  r.t_start_s = 0.5;
  r.duration_s = 2.0;
  const ReferenceSampler<float> s(r, 1e-3, false, 0.0);
  const model::ReferenceTrajectory<float> rf = r.Cast<float>();
  for (uint32_t k = 0; k < 4000; k += 7) {
    const ReferenceSample<float> a = s.At(k), b = rf.At(static_cast<float>(k) * 1e-3F);
    EXPECT_EQ(a.position_rad, b.position_rad) << k;
    EXPECT_EQ(a.velocity_rad_s, b.velocity_rad_s) << k;
    EXPECT_EQ(a.acceleration_rad_s2, b.acceleration_rad_s2) << k;
  }
}

}  // namespace
}  // namespace hil::control
