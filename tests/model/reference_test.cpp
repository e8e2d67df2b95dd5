// Reference trajectories (Assumption 4): analytic ẋ_d, ẍ_d against finite
// differences, and Bounds() against dense sampling.
#include "common/model/reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hil::model {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<ReferenceTrajectory<double>> Trajectories() {
  ReferenceTrajectory<double> ex1;  // π/4 + sin(π t / 4)
  ex1.offset_rad = kPi / 4;
  ex1.amplitude_rad = 1.0;
  ex1.angular_frequency_rad_s = kPi / 4;
  ReferenceTrajectory<double> phased = ex1;
  phased.offset_rad = -0.3;
  phased.amplitude_rad = 0.7;
  phased.angular_frequency_rad_s = 2 * kPi / 3;
  phased.phase_rad = 0.4;
  ReferenceTrajectory<double> mj;
  mj.shape = ReferenceShape::kMinimumJerk;
  mj.start_rad = 0.2;
  mj.goal_rad = -1.3;
  mj.t_start_s = 1.0;
  mj.duration_s = 2.5;
  ReferenceTrajectory<double> mj_up = mj;
  mj_up.start_rad = -0.5;
  mj_up.goal_rad = 2.0;
  mj_up.t_start_s = 0.0;
  mj_up.duration_s = 0.8;
  return {ex1, phased, mj, mj_up};
}

TEST(ReferenceTrajectory, AnalyticDerivativesMatchFiniteDifferences) {
  const double h = 1e-5;
  for (const auto& r : Trajectories()) {
    const ReferenceBounds b = r.Bounds();
    for (double t = 0.013; t < 5.0; t += 0.0371) {
      // Skip the minimum-jerk corners (ẍ_d is continuous there but x⃛ is not).
      if (r.shape == ReferenceShape::kMinimumJerk &&
          (std::fabs(t - r.t_start_s) < 2 * h ||
           std::fabs(t - r.t_start_s - r.duration_s) < 2 * h)) {
        continue;
      }
      const auto c = r.At(t), lo = r.At(t - h), hi = r.At(t + h);
      EXPECT_NEAR(c.velocity_rad_s, (hi.position_rad - lo.position_rad) / (2 * h),
                  1e-6 * (1 + b.velocity_rad_s))
          << "t=" << t;
      EXPECT_NEAR(c.acceleration_rad_s2, (hi.velocity_rad_s - lo.velocity_rad_s) / (2 * h),
                  1e-5 * (1 + b.acceleration_rad_s2))
          << "t=" << t;
    }
  }
}

TEST(ReferenceTrajectory, MinimumJerkStartsAndEndsAtRestOnItsEndpoints) {
  const auto mj = Trajectories()[2];
  for (double t : {0.0, 0.5, 1.0}) {
    const auto s = mj.At(t);
    EXPECT_EQ(s.position_rad, 0.2);
    EXPECT_EQ(s.velocity_rad_s, 0.0);
  }
  const auto mid = mj.At(1.0 + 1.25);
  EXPECT_NEAR(mid.position_rad, (0.2 - 1.3) / 2, 1e-12);
  EXPECT_NEAR(mid.acceleration_rad_s2, 0.0, 1e-12);
  for (double t : {3.5, 4.0, 100.0}) {
    const auto s = mj.At(t);
    EXPECT_DOUBLE_EQ(s.position_rad, -1.3);
    EXPECT_EQ(s.acceleration_rad_s2, 0.0);
  }
  // C²: velocity and acceleration → 0 at both corners.
  EXPECT_NEAR(mj.At(1.0 + 1e-6).acceleration_rad_s2, 0.0, 1e-3);
  EXPECT_NEAR(mj.At(3.5 - 1e-6).acceleration_rad_s2, 0.0, 1e-3);
}

TEST(ReferenceTrajectory, BoundsAreTightAgainstDenseSampling) {
  for (const auto& r : Trajectories()) {
    const ReferenceBounds b = r.Bounds();
    double p = 0, v = 0, a = 0;
    for (double t = 0.0; t <= 20.0; t += 1e-4) {
      const auto s = r.At(t);
      p = std::fmax(p, std::fabs(s.position_rad));
      v = std::fmax(v, std::fabs(s.velocity_rad_s));
      a = std::fmax(a, std::fabs(s.acceleration_rad_s2));
    }
    // Never exceeded...
    EXPECT_LE(p, b.position_rad * (1 + 1e-12));
    EXPECT_LE(v, b.velocity_rad_s * (1 + 1e-12));
    EXPECT_LE(a, b.acceleration_rad_s2 * (1 + 1e-12));
    // ... and reached (tight).
    EXPECT_NEAR(p, b.position_rad, 1e-6 * b.position_rad);
    EXPECT_NEAR(v, b.velocity_rad_s, 1e-6 * b.velocity_rad_s);
    EXPECT_NEAR(a, b.acceleration_rad_s2, 1e-6 * b.acceleration_rad_s2);
  }
}

TEST(ReferenceTrajectory, FloatCastAgreesWithDouble) {
  for (const auto& r : Trajectories()) {
    const auto f = r.Cast<float>();
    for (double t = 0.0; t < 5.0; t += 0.01) {
      const auto sd = r.At(t);
      const auto sf = f.At(static_cast<float>(t));
      ASSERT_NEAR(static_cast<double>(sf.position_rad), sd.position_rad, 1e-5);
      ASSERT_NEAR(static_cast<double>(sf.velocity_rad_s), sd.velocity_rad_s, 1e-4);
    }
  }
}

}  // namespace
}  // namespace hil::model
