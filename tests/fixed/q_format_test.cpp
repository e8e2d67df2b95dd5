// Fixed<F, Storage>: arithmetic, rounding, saturation at the limits, format
// conversion. Run also under -fsanitize=undefined (fixed_ubsan_test): every
// overflow path must be free of undefined behaviour.
#include "common/fixed/q_format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

namespace hil::fixed {
namespace {

// Q1.30 holds [-2, 2): 2 itself saturates.
static_assert(Fixed<30, int32_t>(2) == Fixed<30, int32_t>::Max());

// Compile-time checks: the type is usable in constant expressions.
static_assert((Q16(1.5) * Q16(2.0)).raw() == 3 << 16);
static_assert((Q16(1) / Q16(4)).raw() == 1 << 14);
static_assert(Q16::Max() + Q16(1) == Q16::Max());
static_assert(-Q16::Min() == Q16::Max());
static_assert(Q32(-2.5).raw() == -(int64_t{5} << 31));
static_assert(Q16::FromRaw(123).raw() == 123);

template <typename T>
class FixedArithmeticTest : public ::testing::Test {};
using Formats = ::testing::Types<Q16, Q32, Fixed<24, int32_t>, Fixed<0, int32_t>,
                                 Fixed<48, int64_t>, Fixed<29, int32_t>>;
TYPED_TEST_SUITE(FixedArithmeticTest, Formats);

TYPED_TEST(FixedArithmeticTest, SmallIntegersAreExactAndOperationsMatchIntegers) {
  using T = TypeParam;
  EXPECT_EQ((T(1) + T(1)), T(2));
  EXPECT_EQ((T(1) - T(2)), T(-1));
  EXPECT_EQ((T(-1) * T(1)), T(-1));
  EXPECT_EQ((T(1) / T(1)), T(1));
  EXPECT_EQ(-T(1), T(-1));
  EXPECT_EQ(T(1).ToDouble(), 1.0);
  EXPECT_EQ(T(-1).ToFloat(), -1.0f);
}

TYPED_TEST(FixedArithmeticTest, AddSubSaturateAtBothLimits) {
  using T = TypeParam;
  const T one = T(1);
  EXPECT_EQ(T::Max() + one, T::Max());
  EXPECT_EQ(T::Max() + T::Max(), T::Max());
  EXPECT_EQ(T::Min() - one, T::Min());
  EXPECT_EQ(T::Min() + T::Min(), T::Min());
  EXPECT_EQ(T::Max() - T::Min(), T::Max());
  EXPECT_EQ(T::Min() - T::Max(), T::Min());
  EXPECT_EQ(-T::Min(), T::Max());
  EXPECT_EQ(T::Max() + T::Min(), T::FromRaw(-1));
  T acc = T::Max();
  acc += one;
  EXPECT_EQ(acc, T::Max());
  acc = T::Min();
  acc -= one;
  EXPECT_EQ(acc, T::Min());
}

TYPED_TEST(FixedArithmeticTest, MulDivSaturateAtBothLimits) {
  using T = TypeParam;
  EXPECT_EQ(T::Max() * T::Max(), T::Max());
  EXPECT_EQ(T::Min() * T::Min(), T::Max());
  EXPECT_EQ(T::Min() * T::Max(), T::Min());
  EXPECT_EQ(T::Max() * T::Min(), T::Min());
  EXPECT_EQ(T::Min() * T(-1), T::Max());  // -min does not exist: saturate
  EXPECT_EQ(T::Max() * T(1), T::Max());
  EXPECT_EQ(T::Min() * T(1), T::Min());
  // Division by a small number overflows; by zero saturates by sign.
  EXPECT_EQ(T::Max() / T::Epsilon(), T::Max());
  EXPECT_EQ(T::Min() / T::Epsilon(), T::Min());
  EXPECT_EQ(T(1) / T(), T::Max());
  EXPECT_EQ(T(-1) / T(), T::Min());
  EXPECT_EQ(T() / T(), T());
  EXPECT_EQ(T::Min() / T(-1), T::Max());
  EXPECT_EQ(T::Min() / T::Min(), T(1));
}

TYPED_TEST(FixedArithmeticTest, ConversionsSaturateAndMapNanToZero) {
  using T = TypeParam;
  EXPECT_EQ(T(1e30), T::Max());
  EXPECT_EQ(T(-1e30), T::Min());
  EXPECT_EQ(T(std::numeric_limits<double>::infinity()), T::Max());
  EXPECT_EQ(T(-std::numeric_limits<double>::infinity()), T::Min());
  EXPECT_EQ(T(std::numeric_limits<double>::quiet_NaN()), T());
  EXPECT_EQ(T(1e30f), T::Max());
  EXPECT_EQ(T(-1e30f), T::Min());
  EXPECT_EQ(T(std::numeric_limits<float>::quiet_NaN()), T());
  EXPECT_EQ(T(std::numeric_limits<int>::max()),
            T::kIntBits >= 31 ? T::FromRaw(static_cast<typename T::StorageType>(
                                    int64_t{std::numeric_limits<int>::max()} << T::kFracBits))
                              : T::Max());
  EXPECT_EQ(T(std::numeric_limits<int>::min()),
            T::kIntBits >= 31
                ? T::FromRaw(static_cast<typename T::StorageType>(
                      int64_t{std::numeric_limits<int>::min()} * (int64_t{1} << T::kFracBits)))
                : T::Min());
}

TEST(FixedRoundingTest, FromDoubleRoundsToNearestTiesAwayFromZero) {
  const double lsb = std::ldexp(1.0, -16);
  EXPECT_EQ(Q16(0.49 * lsb).raw(), 0);
  EXPECT_EQ(Q16(0.5 * lsb).raw(), 1);
  EXPECT_EQ(Q16(-0.5 * lsb).raw(), -1);
  EXPECT_EQ(Q16(1.49 * lsb).raw(), 1);
  EXPECT_EQ(Q16(-1.51 * lsb).raw(), -2);
  EXPECT_EQ(Q16(3.14159).raw(), 205887);  // 3.14159 * 65536 = 205887.4
}

TEST(FixedRoundingTest, MulRoundsToNearestAndIsSignSymmetric) {
  // 3 LSB * 0.5 = 1.5 LSB -> 2 LSB (tie away from zero); -1.5 LSB -> -2.
  const Q16 three = Q16::FromRaw(3);
  EXPECT_EQ((three * Q16(0.5)).raw(), 2);
  EXPECT_EQ((-three * Q16(0.5)).raw(), -2);
  EXPECT_EQ((three * Q16(-0.5)).raw(), -2);
  EXPECT_EQ((Q16::FromRaw(5) * Q16(0.25)).raw(), 1);  // 1.25 -> 1
  EXPECT_EQ((Q16::FromRaw(7) * Q16(0.25)).raw(), 2);  // 1.75 -> 2
  // Random operands against the exactly rounded double result.
  uint32_t seed = 12345;
  auto next = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return static_cast<int32_t>(seed >> 8) - (1 << 23);  // about ±128 in Q16
  };
  for (int i = 0; i < 20000; ++i) {
    const Q16 a = Q16::FromRaw(next());
    const Q16 b = Q16::FromRaw(next() >> 4);
    const double exact = a.ToDouble() * b.ToDouble();
    EXPECT_LE(std::fabs((a * b).ToDouble() - exact), 0.5 * std::ldexp(1.0, -16)) << i;
    if (b.raw() != 0) {
      const double q = a.ToDouble() / b.ToDouble();
      if (std::fabs(q) < 30000.0) {
        EXPECT_LE(std::fabs((a / b).ToDouble() - q), 0.5 * std::ldexp(1.0, -16)) << i;
      }
    }
  }
}

TEST(FixedRoundingTest, WideMulAndDivAreCorrectlyRounded) {
  // Q32 products go through the 128-bit path: compare with long double where
  // it has 64 significant bits (x86), else with double at a looser bound.
  uint64_t seed = 987654321u;
  auto next = [&seed] {
    seed = seed * 6364136223846793005u + 1442695040888963407u;
    return static_cast<int64_t>(seed >> 20) - (int64_t{1} << 43);  // about ±2048
  };
  for (int i = 0; i < 20000; ++i) {
    const Q32 a = Q32::FromRaw(next());
    const Q32 b = Q32::FromRaw(next());
    const long double exact = static_cast<long double>(a.raw()) *
                              static_cast<long double>(b.raw()) / 18446744073709551616.0L;
    const long double got = static_cast<long double>((a * b).raw()) / 4294967296.0L;
    EXPECT_LE(std::fabs(static_cast<double>(got - exact)),
              0.5000001 * std::ldexp(1.0, -32) + std::fabs(static_cast<double>(exact)) * 1e-18)
        << i;
    const long double q = static_cast<long double>(a.raw()) / static_cast<long double>(b.raw());
    if (std::fabs(static_cast<double>(q)) < 1e6) {
      const long double gq = static_cast<long double>((a / b).raw()) / 4294967296.0L;
      EXPECT_LE(std::fabs(static_cast<double>(gq - q)),
                0.5000001 * std::ldexp(1.0, -32) + std::fabs(static_cast<double>(q)) * 1e-18)
          << i;
    }
  }
}

TEST(FixedConversionTest, BetweenFormatsRoundsAndSaturates) {
  EXPECT_EQ(Q32::From(Q16(1.25)), Q32(1.25));
  EXPECT_EQ(Q16::From(Q32(1.25)), Q16(1.25));
  // 1.5 LSB of Q16 expressed in Q32 -> rounds away from zero to 2 LSB.
  EXPECT_EQ(Q16::From(Q32::FromRaw(int64_t{3} << 15)).raw(), 2);
  EXPECT_EQ(Q16::From(Q32::FromRaw(-(int64_t{3} << 15))).raw(), -2);
  EXPECT_EQ(Q16::From(Q32(1e6)), Q16::Max());
  EXPECT_EQ(Q16::From(Q32(-1e6)), Q16::Min());
  EXPECT_EQ(Q16::From(Q32::Min()), Q16::Min());
  using Q8 = Fixed<8, int32_t>;
  EXPECT_EQ(Q16::From(Q8::Max()), Q16::Max());  // 2^23 does not fit Q15.16
  EXPECT_EQ(Q16::From(Q8(-3.5)), Q16(-3.5));
}

TEST(FixedConversionTest, WidePathKeepsIncrementsBelowTheNarrowResolution) {
  // A 1e-7 increment (Example 1 adaptation at 10 kHz) is 0 in Q16 but kept by
  // MulWide into Q32: 10000 steps add up to 1e-3 within 0.2 %.
  const Q16 dt(1e-4);
  const Q16 drive(1e-3);
  EXPECT_EQ((dt * drive).raw(), 0);
  Q32 acc{};
  for (int i = 0; i < 10000; ++i) acc += MulWide(dt, drive);
  EXPECT_NEAR(acc.ToDouble(), dt.ToDouble() * drive.ToDouble() * 1e4, 1e-9);
  EXPECT_NEAR(acc.ToDouble(), 1e-3, 1e-3 * 0.1);  // dt and drive themselves quantized
}

TEST(FixedComparisonTest, OrderingAndAbsAndSqrt) {
  EXPECT_LT(Q16(-1.0), Q16(0.5));
  EXPECT_LE(Q16(0.5), Q16(0.5));
  EXPECT_GT(Q16::Max(), Q16::Min());
  EXPECT_GE(Q16(2.0), Q16(1.99));
  EXPECT_NE(Q16(2.0), Q16(1.99));
  EXPECT_EQ(abs(Q16(-2.5)), Q16(2.5));
  EXPECT_EQ(abs(Q16::Min()), Q16::Max());
  EXPECT_EQ(sqrt(Q16(-4.0)), Q16());
  EXPECT_EQ(sqrt(Q16(4.0)), Q16(2.0));
  EXPECT_NEAR(sqrt(Q16(2.0)).ToDouble(), std::sqrt(2.0), 0.5 * std::ldexp(1.0, -16));
  EXPECT_NEAR(sqrt(Q16::Max()).ToDouble(), std::sqrt(Q16::Max().ToDouble()),
              0.5 * std::ldexp(1.0, -16));
  EXPECT_NEAR(sqrt(Q32(2.0)).ToDouble(), std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(sqrt(Q32::Max()).ToDouble(), std::sqrt(Q32::Max().ToDouble()), 1e-9);
}

}  // namespace
}  // namespace hil::fixed
