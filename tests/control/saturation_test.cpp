// Properties the SP-SD law needs of every saturation function σ (paper
// Section III-A): σ(0) = 0, odd, strictly increasing, |σ| ≤ M, globally
// Lipschitz with constant MaxSlope(); for linear_tanh, exactly linear below
// the knee and C¹ at it; SaturationIntegral = ∫₀^s σ(r) dr.
#include "common/control/saturation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace hil::control {
namespace {

struct Shape {
  std::string name;
  Saturation<double> sat;
};

std::vector<Shape> Shapes() {
  return {
      {"tanh_M5", {SaturationShape::kTanh, 5.0, 0.5}},
      {"tanh_M2", {SaturationShape::kTanh, 2.0, 0.5}},
      {"linear_tanh_M2_c0.5", {SaturationShape::kLinearTanh, 2.0, 0.5}},
      {"linear_tanh_M5_c0.2", {SaturationShape::kLinearTanh, 5.0, 0.2}},
      {"linear_tanh_M1_c0.9", {SaturationShape::kLinearTanh, 1.0, 0.9}},
  };
}

// Dense grid on [-6, 6]: far enough into the tails to see the bound, close
// enough that tanh's increments stay above double resolution.
std::vector<double> Grid(double lo = -6.0, double hi = 6.0, double h = 1e-3) {
  std::vector<double> g;
  const int n = static_cast<int>(std::lround((hi - lo) / h));
  for (int i = 0; i <= n; ++i) g.push_back(lo + h * i);
  return g;
}

TEST(Saturation, IsZeroAtZero) {
  for (const auto& s : Shapes()) EXPECT_EQ(s.sat(0.0), 0.0) << s.name;
}

TEST(Saturation, IsOdd) {
  for (const auto& s : Shapes()) {
    for (double x : Grid(-30.0, 30.0, 1e-2)) {
      ASSERT_EQ(s.sat(-x), -s.sat(x)) << s.name << " at " << x;
    }
  }
}

TEST(Saturation, IsStrictlyIncreasingOnDenseGrid) {
  for (const auto& s : Shapes()) {
    // Where tanh's argument reaches ~6 (further out doubles round to ±M).
    const double reach =
        s.sat.shape == SaturationShape::kTanh ? 6.0 : s.sat.knee + 6.0 * (1.0 - s.sat.knee);
    const auto g = Grid(-reach, reach, 1e-3);
    for (std::size_t i = 1; i < g.size(); ++i) {
      ASSERT_LT(s.sat(g[i - 1]), s.sat(g[i]))
          << s.name << " between " << g[i - 1] << " and " << g[i];
    }
    // Far out, double resolution makes it flat but never decreasing.
    const auto wide = Grid(-200.0, 200.0, 0.05);
    for (std::size_t i = 1; i < wide.size(); ++i) ASSERT_LE(s.sat(wide[i - 1]), s.sat(wide[i]));
  }
}

TEST(Saturation, SignMatchesArgument) {
  // σ(s)·s > 0 for s ≠ 0.
  for (const auto& s : Shapes()) {
    for (double x : Grid(-30.0, 30.0, 1e-2)) {
      if (std::fabs(x) > 1e-12) {
        ASSERT_GT(s.sat(x) * x, 0.0) << s.name << " at " << x;
      }
    }
  }
}

TEST(Saturation, IsBoundedByMAndApproachesIt) {
  for (const auto& s : Shapes()) {
    const double m = s.sat.Bound();
    for (double x : Grid(-1e3, 1e3, 0.5)) ASSERT_LE(std::fabs(s.sat(x)), m) << s.name;
    for (double x : {1e6, 1e300, std::numeric_limits<double>::infinity()}) {
      EXPECT_LE(std::fabs(s.sat(x)), m) << s.name;
    }
    EXPECT_NEAR(s.sat(50.0), m, 1e-12 * m) << s.name;
    EXPECT_NEAR(s.sat(-50.0), -m, 1e-12 * m) << s.name;
  }
}

TEST(Saturation, MaxSlopeMatchesNumericalDerivative) {
  for (const auto& s : Shapes()) {
    const double h = 1e-6;
    double max_slope = 0.0;
    for (double x : Grid(-6.0, 6.0, 1e-3)) {
      const double d = (s.sat(x + h) - s.sat(x - h)) / (2 * h);
      max_slope = std::fmax(max_slope, d);
    }
    EXPECT_NEAR(max_slope, s.sat.MaxSlope(), 1e-6 * s.sat.MaxSlope()) << s.name;
    EXPECT_EQ(s.sat.MaxSlope(), s.sat.bound) << s.name;
  }
}

TEST(Saturation, IsGloballyLipschitzWithMaxSlope) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> wide(-20.0, 20.0);
  std::uniform_real_distribution<double> small(-1e-3, 1e-3);
  for (const auto& s : Shapes()) {
    const double l = s.sat.MaxSlope();
    for (int i = 0; i < 200000; ++i) {
      const double a = wide(rng);
      const double b = (i % 2) ? wide(rng) : a + small(rng);
      ASSERT_LE(std::fabs(s.sat(a) - s.sat(b)), l * std::fabs(a - b) * (1 + 1e-12) + 1e-15)
          << s.name << " a=" << a << " b=" << b;
    }
  }
}

TEST(Saturation, LinearTanhIsExactlyLinearBelowKnee) {
  for (const auto& s : Shapes()) {
    if (s.sat.shape != SaturationShape::kLinearTanh) continue;
    const double c = s.sat.knee;
    for (double x : Grid(-c, c, c / 1000.0)) {
      if (std::fabs(x) <= c) {
        ASSERT_EQ(s.sat(x), s.sat.bound * x) << s.name << " at " << x;
      }
    }
    EXPECT_EQ(s.sat(c), s.sat.bound * c) << s.name;
    // Just past the knee it is strictly below the line.
    EXPECT_LT(s.sat(c + 0.1), s.sat.bound * (c + 0.1)) << s.name;
  }
}

TEST(Saturation, LinearTanhIsContinuouslyDifferentiableAtKnee) {
  for (const auto& s : Shapes()) {
    if (s.sat.shape != SaturationShape::kLinearTanh) continue;
    const double c = s.sat.knee, m = s.sat.bound;
    for (double h : {1e-4, 1e-5, 1e-6}) {
      // Value continuity.
      EXPECT_NEAR(s.sat(c + h), s.sat(c - h), 2.0 * m * h * (1 + 1e-6)) << s.name;
      // One-sided slopes both → M (the tail's slope at the knee is M·1).
      const double left = (s.sat(c) - s.sat(c - h)) / h;
      const double right = (s.sat(c + h) - s.sat(c)) / h;
      EXPECT_NEAR(left, m, 1e-6 * m) << s.name;
      // tanh'' (0) = 0, so the right slope differs from M by O(h²).
      EXPECT_NEAR(right, m, 10.0 * m * h + 1e-6 * m) << s.name << " h=" << h;
    }
  }
}

// Composite Simpson on [0, s] with n (even) intervals.
double Simpson(const Saturation<double>& sat, double s, int n) {
  const double h = s / n;
  double acc = sat(0.0) + sat(s);
  for (int i = 1; i < n; ++i) acc += (i % 2 ? 4.0 : 2.0) * sat(h * i);
  return acc * h / 3.0;
}

TEST(Saturation, IntegralMatchesNumericalQuadrature) {
  for (const auto& s : Shapes()) {
    for (double x :
         {-40.0, -7.3, -1.0, -0.49, -0.1, 0.0, 0.05, 0.2, 0.5, 0.9, 1.3, 3.0, 12.5, 40.0}) {
      const double q = (x == 0.0) ? 0.0 : Simpson(s.sat, x, 200000);
      EXPECT_NEAR(SaturationIntegral(s.sat, x), q, 1e-9 * (1.0 + std::fabs(q)))
          << s.name << " s=" << x;
    }
    // Even in s, and positive away from 0 (V2's potential term).
    EXPECT_EQ(SaturationIntegral(s.sat, 2.5), SaturationIntegral(s.sat, -2.5)) << s.name;
    EXPECT_GT(SaturationIntegral(s.sat, 1e-3), 0.0) << s.name;
    // No overflow far out: grows like M·|s|.
    const double far = SaturationIntegral(s.sat, 1e6);
    EXPECT_TRUE(std::isfinite(far)) << s.name;
    EXPECT_NEAR(far / 1e6, s.sat.bound, 1e-5 * s.sat.bound) << s.name;
  }
}

TEST(Saturation, ZeroBoundSwitchesTermOff) {
  const Saturation<double> off{SaturationShape::kTanh, 0.0, 0.5};
  for (double x : {-10.0, -1.0, 0.0, 3.0}) EXPECT_EQ(off(x), 0.0);
  EXPECT_EQ(off.MaxSlope(), 0.0);
}

TEST(Saturation, FloatInstantiationAgreesWithDouble) {
  for (const auto& s : Shapes()) {
    const Saturation<float> f = s.sat.Cast<float>();
    for (double x : Grid(-8.0, 8.0, 0.01)) {
      const double fd = static_cast<double>(f(static_cast<float>(x)));
      ASSERT_NEAR(fd, s.sat(x), 2e-6 * s.sat.bound) << s.name << " at " << x;
    }
  }
}

}  // namespace
}  // namespace hil::control
