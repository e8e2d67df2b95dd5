// Error bounds of the fixed-point tanh / sin / cos, measured on dense sweeps
// against libm evaluated at the *represented* argument. The bounds asserted
// here are the ones documented in docs/fixed_point.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <ostream>
#include <string>

#include "common/fixed/fixed_scalar_math.hpp"
#include "tests/support/case_name.hpp"

namespace hil::fixed {
namespace {

template <typename T, typename F, typename G>
double MaxError(F fixed_fn, G ref_fn, double lo, double hi, double step) {
  double worst = 0.0;
  for (double x = lo; x <= hi; x += step) {
    const T q(x);
    worst = std::fmax(worst, std::fabs(fixed_fn(q).ToDouble() - ref_fn(q.ToDouble())));
  }
  return worst;
}

template <typename T>
double HalfLsb() {
  return 0.5 * std::ldexp(1.0, -T::kFracBits);
}

// Documented bounds: interpolation + Q30 arithmetic, on top of 1/2 LSB output.
constexpr double kTanhCoreError = 1.2e-8;  // |x| < 8: 1.01e-8 interpolation + rounding
constexpr double kTanhTailError = 2.3e-7;  // |x| >= 8 returns ±1: 1 - tanh(8)
constexpr double kSinCoreError = 3e-9;     // 9.4e-10 interpolation + rounding

TEST(FixedTanhTest, Q16ErrorIsBelowHalfLsbPlusCoreBound) {
  const auto f = [](Q16 x) { return Tanh(x); };
  const auto r = [](double x) { return std::tanh(x); };
  // Every Q16 value in [-10, 10]: 1.3 M points.
  double worst = 0.0;
  for (int32_t raw = -10 * 65536; raw <= 10 * 65536; ++raw) {
    const Q16 q = Q16::FromRaw(raw);
    worst = std::fmax(worst, std::fabs(f(q).ToDouble() - r(q.ToDouble())));
  }
  EXPECT_LE(worst, HalfLsb<Q16>() + kTanhCoreError) << worst;
  EXPECT_EQ(Tanh(Q16(100.0)), Q16(1));
  EXPECT_EQ(Tanh(Q16::Min()), Q16(-1));
  EXPECT_EQ(Tanh(Q16()), Q16());
}

TEST(FixedTanhTest, Q32ErrorInsideTableAndInTail) {
  const auto f = [](Q32 x) { return Tanh(x); };
  const auto r = [](double x) { return std::tanh(x); };
  const double core = MaxError<Q32>(f, r, -7.999, 7.999, 1.3e-5);
  EXPECT_LE(core, HalfLsb<Q32>() + kTanhCoreError) << core;
  const double tail = MaxError<Q32>(f, r, 8.0, 40.0, 1e-3);
  EXPECT_LE(tail, kTanhTailError) << tail;
  RecordProperty("tanh_q32_core_max_error", std::to_string(core));
}

TEST(FixedTanhTest, IsOddAndMonotone) {
  Q16 prev = Tanh(Q16(-9.0));
  for (int32_t raw = -9 * 65536; raw <= 9 * 65536; raw += 7) {
    const Q16 x = Q16::FromRaw(raw);
    const Q16 y = Tanh(x);
    EXPECT_EQ(Tanh(-x), -y);
    EXPECT_GE(y, prev) << x.ToDouble();
    prev = y;
  }
}

// Largest |sin or cos in Q − libm| over [lo, hi] in steps of `step`.
template <typename Q, bool kCosine>
double SinCosError(double lo, double hi, double step) {
  const auto f = [](Q x) { return kCosine ? Cos(x) : Sin(x); };
  const auto r = [](double x) { return kCosine ? std::cos(x) : std::sin(x); };
  return MaxError<Q>(f, r, lo, hi, step);
}

struct SinCosCase {
  const char* name;
  double (*max_error)(double lo, double hi, double step);
  double lo, hi, step;
  double half_lsb;  // of the format's output
};

// The case by its name in failure messages.
void PrintTo(const SinCosCase& c, std::ostream* os) { *os << c.name; }

class FixedSinCosError : public ::testing::TestWithParam<SinCosCase> {};

TEST_P(FixedSinCosError, IsBelowHalfLsbPlusCoreBound) {
  const SinCosCase& c = GetParam();
  EXPECT_LE(c.max_error(c.lo, c.hi, c.step), c.half_lsb + kSinCoreError);
}

// Q16: dense near the origin, sparse out to the format's limit (range
// reduction). Q32: a wide range, and large arguments where libm at the
// represented value is still the reference.
INSTANTIATE_TEST_SUITE_P(
    Ranges, FixedSinCosError,
    ::testing::Values(
        SinCosCase{"Q16Sin", SinCosError<Q16, false>, -20.0, 20.0, 1.1e-4, HalfLsb<Q16>()},
        SinCosCase{"Q16Cos", SinCosError<Q16, true>, -20.0, 20.0, 1.1e-4, HalfLsb<Q16>()},
        SinCosCase{"Q16SinWhole", SinCosError<Q16, false>, -32767.0, 32767.0, 0.37, HalfLsb<Q16>()},
        SinCosCase{"Q16CosWhole", SinCosError<Q16, true>, -32767.0, 32767.0, 0.37, HalfLsb<Q16>()},
        SinCosCase{"Q32Sin", SinCosError<Q32, false>, -10.0, 10.0, 1.7e-5, HalfLsb<Q32>()},
        SinCosCase{"Q32Cos", SinCosError<Q32, true>, -10.0, 10.0, 1.7e-5, HalfLsb<Q32>()},
        SinCosCase{"Q32SinLarge", SinCosError<Q32, false>, -1e6, 1e6, 97.3, HalfLsb<Q32>()}),
    hil::testing::CaseName());

TEST(FixedSinCosTest, ExactAtQuadrantPoints) {
  EXPECT_EQ(Sin(Q16()), Q16());
  EXPECT_EQ(Cos(Q16()), Q16(1));
  EXPECT_NEAR(Sin(Q32(1.5707963267948966)).ToDouble(), 1.0, 1e-9);
  EXPECT_NEAR(Cos(Q32(3.141592653589793)).ToDouble(), -1.0, 1e-9);
}

TEST(FixedScalarMathTest, GenericNamesDispatchToFixed) {
  EXPECT_EQ(math::Tanh(Q16(0.5)), Tanh(Q16(0.5)));
  EXPECT_EQ(math::Sin(Q16(0.5)), Sin(Q16(0.5)));
  EXPECT_EQ(math::Cos(Q16(0.5)), Cos(Q16(0.5)));
  EXPECT_EQ(math::Abs(Q16(-0.5)), Q16(0.5));
  EXPECT_TRUE(math::IsFinite(Q16::Max()));
  EXPECT_EQ(math::FromDouble<Q16>(2.5), Q16(2.5));
  EXPECT_EQ(math::ToDouble(Q16(2.5)), 2.5);
  EXPECT_EQ(math::Clamp(Q16(7.0), Q16(-1.0), Q16(1.0)), Q16(1.0));
  EXPECT_EQ(math::Sqrt(Q32(9.0)), Q32(3.0));
  // Accumulator: Q16 -> Q32, exact products.
  static_assert(std::is_same_v<math::Accumulator<Q16>, Q32>);
  static_assert(std::is_same_v<math::Accumulator<Q32>, Q32>);
  static_assert(std::is_same_v<math::Accumulator<float>, float>);
  const Q32 acc = math::MulAdd<Q16>(Q32(), Q16(1e-4), Q16(1e-3));
  EXPECT_GT(acc.raw(), 0);
  EXPECT_EQ(math::Narrow<Q16>(Q32(1.25)), Q16(1.25));
  // double/float still work through the same names.
  EXPECT_EQ(math::Tanh(0.5), std::tanh(0.5));
  EXPECT_EQ(math::Sin(0.5f), std::sin(0.5f));
}

// The control task's decode: raw / per_unit straight to the scalar. Q16 by
// integer rounding equals the double route (FromDouble(raw / per_unit)) on
// the whole State position and velocity ranges sampled here; float is one
// correctly rounded division; double is the codec's value exactly.
TEST(FromScaled, Q16EqualsTheDoubleRouteOverTheStateRanges) {
  int mismatches = 0;
  for (int32_t raw = -134217728; raw <= 134217727; raw += 4099) {
    const Q16 a = math::FromScaled<Q16>(raw, 1000000);
    const Q16 b = Q16::FromDouble(static_cast<double>(raw) / 1e6);
    mismatches += a.raw() != b.raw() ? 1 : 0;
  }
  for (int32_t raw = -8388608; raw <= 8388607; raw += 257) {
    const Q16 a = math::FromScaled<Q16>(raw, 10000);
    const Q16 b = Q16::FromDouble(static_cast<double>(raw) / 1e4);
    mismatches += a.raw() != b.raw() ? 1 : 0;
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(FromScaled, Q16RoundsHalfAwayFromZeroAndSaturates) {
  // 1 / 131072 is half an LSB of Q16: rounds away from zero either side.
  EXPECT_EQ(math::FromScaled<Q16>(1, 131072).raw(), 1);
  EXPECT_EQ(math::FromScaled<Q16>(-1, 131072).raw(), -1);
  EXPECT_EQ(math::FromScaled<Q16>(1, 131073).raw(), 0);
  EXPECT_EQ(math::FromScaled<Q16>(-3, 2).raw(), -98304);  // -1.5
  EXPECT_EQ(math::FromScaled<Q16>(2147483647, 1).raw(), Q16::Max().raw());
  EXPECT_EQ(math::FromScaled<Q16>(-2147483647 - 1, 1).raw(), Q16::Min().raw());
}

TEST(FromScaled, FloatIsOneRoundingOfTheQuotientAndDoubleIsExact) {
  for (int32_t raw = -134217728; raw <= 134217727; raw += 65537) {
    const double exact = static_cast<double>(raw) / 1e6;
    EXPECT_EQ(math::FromScaled<double>(raw, 1000000), exact);
    const float f = math::FromScaled<float>(raw, 1000000);
    EXPECT_LE(std::fabs(static_cast<double>(f) - exact),
              std::fabs(exact) * static_cast<double>(std::numeric_limits<float>::epsilon()));
  }
}

// The task's encode: S to the wire's integer, the same integer as the double
// route (protocol's ToRaw on static_cast<double>(x), reproduced here).
int64_t DoubleRoute(double x, double per_unit, int64_t min, int64_t max) {
  if (!std::isfinite(x)) return 0 < min ? min : (0 > max ? max : 0);
  const double scaled = std::round(x * per_unit);
  if (scaled < static_cast<double>(min)) return min;
  if (scaled > static_cast<double>(max)) return max;
  return static_cast<int64_t>(scaled);
}

constexpr int64_t kI32Min = std::numeric_limits<int32_t>::min();
constexpr int64_t kI32Max = std::numeric_limits<int32_t>::max();

TEST(ToScaled, FloatGivesTheDoubleRoutesIntegerEverywhere) {
  int mismatches = 0;
  int checked = 0;
  // Every 2^11-th float bit pattern, both signs: subnormals, ties, the
  // saturation edges and far beyond (inf and NaN handled below).
  for (uint32_t bits = 0; bits < 0x7F800000U; bits += 2048U + 7U) {
    for (const uint32_t sign : {0U, 0x80000000U}) {
      const uint32_t b = bits | sign;
      float x = 0.0F;
      std::memcpy(&x, &b, sizeof x);
      for (const int32_t per_unit : {1000000, 10000, 1}) {
        const int64_t a = math::ToScaled<float>(x, per_unit, kI32Min, kI32Max);
        const int64_t d = DoubleRoute(static_cast<double>(x), per_unit, kI32Min, kI32Max);
        mismatches += a != d ? 1 : 0;
        ++checked;
      }
    }
  }
  // Exact halves: 0.5 LSB rounds away from zero.
  EXPECT_EQ(math::ToScaled<float>(0.5F, 1, kI32Min, kI32Max), 1);
  EXPECT_EQ(math::ToScaled<float>(-0.5F, 1, kI32Min, kI32Max), -1);
  EXPECT_EQ(math::ToScaled<float>(2.5F, 1, kI32Min, kI32Max), 3);
  EXPECT_EQ(
      math::ToScaled<float>(std::numeric_limits<float>::quiet_NaN(), 1000000, kI32Min, kI32Max), 0);
  EXPECT_EQ(
      math::ToScaled<float>(std::numeric_limits<float>::infinity(), 1000000, kI32Min, kI32Max), 0);
  EXPECT_EQ(math::ToScaled<float>(3000.0F, 1000000, kI32Min, kI32Max), kI32Max);
  EXPECT_EQ(math::ToScaled<float>(-3000.0F, 1000000, kI32Min, kI32Max), kI32Min);
  EXPECT_GT(checked, 1000000);
  EXPECT_EQ(mismatches, 0);
}

TEST(ToScaled, Q16GivesTheDoubleRoutesInteger) {
  int mismatches = 0;
  for (int64_t raw = kI32Min; raw <= kI32Max; raw += 65521) {
    const Q16 x = Q16::FromRaw(static_cast<int32_t>(raw));
    for (const int32_t per_unit : {1000000, 10000}) {
      const int64_t a = math::ToScaled<Q16>(x, per_unit, kI32Min, kI32Max);
      const int64_t d = DoubleRoute(x.ToDouble(), per_unit, kI32Min, kI32Max);
      mismatches += a != d ? 1 : 0;
    }
  }
  EXPECT_EQ(math::ToScaled<Q16>(Q16::FromRaw(1), 32768, kI32Min, kI32Max), 1);  // 0.5: away
  EXPECT_EQ(math::ToScaled<Q16>(Q16::FromRaw(-1), 32768, kI32Min, kI32Max), -1);
  EXPECT_EQ(mismatches, 0);
}

}  // namespace
}  // namespace hil::fixed
