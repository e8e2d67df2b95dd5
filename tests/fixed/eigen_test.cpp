// Fixed as an Eigen scalar: the operations the controllers use on Vec4.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "common/fixed/fixed_scalar_math.hpp"

namespace hil::fixed {
namespace {

template <typename T>
class FixedEigenTest : public ::testing::Test {};
using Formats = ::testing::Types<Q16, Q32>;
TYPED_TEST_SUITE(FixedEigenTest, Formats);

template <typename T>
Eigen::Matrix<T, 4, 1> Make(double a, double b, double c, double d) {
  Eigen::Matrix<T, 4, 1> v;
  v << T(a), T(b), T(c), T(d);
  return v;
}

template <typename T>
double Lsb() {
  return std::ldexp(1.0, -T::kFracBits);
}

TYPED_TEST(FixedEigenTest, VectorArithmeticMatchesDouble) {
  using T = TypeParam;
  using V = Eigen::Matrix<T, 4, 1>;
  const V x = Make<T>(0.6, -1.25, 0.9, 0.0);
  const V y = Make<T>(2.0, 0.5, -1.5, 3.0);
  const Eigen::Vector4d xd(0.6, -1.25, 0.9, 0.0);
  const Eigen::Vector4d yd(2.0, 0.5, -1.5, 3.0);
  const V sum = x + y;
  const V diff = x - y;
  const V prod = x.cwiseProduct(y);
  const V scaled = x * T(0.25);
  const V lo = x.cwiseMin(y);
  const V hi = x.cwiseMax(y);
  const V mag = (x - y).cwiseAbs();
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(sum(i).ToDouble(), xd(i) + yd(i), 2 * Lsb<T>());
    EXPECT_NEAR(diff(i).ToDouble(), xd(i) - yd(i), 2 * Lsb<T>());
    EXPECT_NEAR(prod(i).ToDouble(), xd(i) * yd(i), 2 * Lsb<T>());
    EXPECT_NEAR(scaled(i).ToDouble(), xd(i) * 0.25, 2 * Lsb<T>());
    EXPECT_NEAR(lo(i).ToDouble(), std::fmin(xd(i), yd(i)), 2 * Lsb<T>());
    EXPECT_NEAR(hi(i).ToDouble(), std::fmax(xd(i), yd(i)), 2 * Lsb<T>());
    EXPECT_NEAR(mag(i).ToDouble(), std::fabs(xd(i) - yd(i)), 2 * Lsb<T>());
  }
  EXPECT_NEAR(x.dot(y).ToDouble(), xd.dot(yd), 8 * Lsb<T>());
  EXPECT_NEAR(x.norm().ToDouble(), xd.norm(), 8 * Lsb<T>());
  EXPECT_NEAR(x.squaredNorm().ToDouble(), xd.squaredNorm(), 8 * Lsb<T>());
  EXPECT_NEAR(x.sum().ToDouble(), xd.sum(), 4 * Lsb<T>());
  EXPECT_EQ(y.maxCoeff(), T(3.0));
  EXPECT_EQ(y.minCoeff(), T(-1.5));
  EXPECT_TRUE(x.allFinite());
}

TYPED_TEST(FixedEigenTest, CompoundOpsZeroConstantAndCast) {
  using T = TypeParam;
  using V = Eigen::Matrix<T, 4, 1>;
  V phi = V::Zero();
  const V inc = Make<T>(1e-3, -2e-3, 0.0, 4e-3);
  for (int k = 0; k < 1000; ++k) phi -= inc;
  EXPECT_NEAR(phi(0).ToDouble(), -1000 * inc(0).ToDouble(), 1e-9);
  EXPECT_NEAR(phi(3).ToDouble(), -1000 * inc(3).ToDouble(), 1e-9);
  const V c = V::Constant(T(0.5));
  EXPECT_EQ(c.sum(), T(2));
  const Eigen::Vector4d back = phi.template cast<double>();
  EXPECT_NEAR(back(1), -1000 * inc(1).ToDouble(), 1e-9);
  EXPECT_TRUE(phi.isApprox(phi));
}

TYPED_TEST(FixedEigenTest, SaturationInsideExpressionsIsElementWise) {
  using T = TypeParam;
  using V = Eigen::Matrix<T, 4, 1>;
  const V big = V::Constant(T::Max());
  const V sum = big + V::Constant(T(1));
  EXPECT_TRUE((sum.array() == T::Max()).all());
  const V neg = -big - V::Constant(T(2));
  EXPECT_TRUE((neg.array() == T::Min()).all());
}

TEST(FixedEigenMatrixTest, SmallMatrixVectorProduct) {
  Eigen::Matrix<Q16, 2, 2> a;
  a << Q16(1.0), Q16(2.0), Q16(-0.5), Q16(0.25);
  Eigen::Matrix<Q16, 2, 1> v;
  v << Q16(4.0), Q16(-8.0);
  const Eigen::Matrix<Q16, 2, 1> r = a * v;
  EXPECT_EQ(r(0), Q16(-12.0));
  EXPECT_EQ(r(1), Q16(-4.0));
}

}  // namespace
}  // namespace hil::fixed
