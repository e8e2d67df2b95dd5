// The project's own float sin/cos/tanh (common/math/portable_float.hpp): close
// to the double-precision library over the ranges the law uses, odd/even as
// the functions are, and saturating where tanh rounds to ±1.
#include "common/math/portable_float.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

namespace hil::math::portable {
namespace {

TEST(PortableFloatTest, SinAndCosWithinAFewUlpOverTheReferenceRange) {
  double worst_sin = 0, worst_cos = 0;
  for (int i = -300000; i <= 300000; ++i) {
    const float x = static_cast<float>(i) * 1e-3F;  // ±300 rad
    worst_sin = std::fmax(worst_sin, std::fabs(static_cast<double>(Sin(x)) - std::sin(static_cast<double>(x))));
    worst_cos = std::fmax(worst_cos, std::fabs(static_cast<double>(Cos(x)) - std::cos(static_cast<double>(x))));
  }
  EXPECT_LT(worst_sin, 3e-7);  // a few ulp of 1.0f (6e-8)
  EXPECT_LT(worst_cos, 3e-7);
}

// sin and cos of a 32-bit turn fraction (one exact reduction for both):
// within 2e-7 of double over the whole circle (every 4093rd of the 2^32
// angles, ~1 million, and the quarter-turn boundaries), and exact at the
// quarter turns.
TEST(PortableFloatTest, SinCosOfTurnsWithin2e7OfDoubleOverTheCircle) {
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  double worst_sin = 0, worst_cos = 0;
  auto check = [&](std::uint32_t turns_q32) {
    const SinCos sc = SinCosOfTurns(turns_q32);
    const double angle = kTwoPi * static_cast<double>(turns_q32) / 4294967296.0;
    worst_sin = std::fmax(worst_sin, std::fabs(static_cast<double>(sc.sin) - std::sin(angle)));
    worst_cos = std::fmax(worst_cos, std::fabs(static_cast<double>(sc.cos) - std::cos(angle)));
  };
  for (std::uint64_t t = 0; t < (std::uint64_t{1} << 32); t += 4093) {
    check(static_cast<std::uint32_t>(t));
  }
  for (std::uint32_t q = 0; q < 8; ++q) {  // around every eighth turn
    for (int d = -3; d <= 3; ++d) check((q << 29) + static_cast<std::uint32_t>(d));
  }
  EXPECT_LT(worst_sin, 2e-7);
  EXPECT_LT(worst_cos, 2e-7);
  const float s[4] = {0.0F, 1.0F, 0.0F, -1.0F}, c[4] = {1.0F, 0.0F, -1.0F, 0.0F};
  for (std::uint32_t q = 0; q < 4; ++q) {
    const SinCos sc = SinCosOfTurns(q << 30);
    EXPECT_EQ(sc.sin, s[q]) << q;
    EXPECT_EQ(sc.cos, c[q]) << q;
  }
}

TEST(PortableFloatTest, TanhWithin5e7AndSaturates) {
  double worst = 0;
  for (int i = -20000; i <= 20000; ++i) {
    const float x = static_cast<float>(i) * 1e-3F;  // ±20
    worst = std::fmax(worst, std::fabs(static_cast<double>(Tanh(x)) - std::tanh(static_cast<double>(x))));
  }
  EXPECT_LT(worst, 5e-7);
  EXPECT_EQ(Tanh(50.0F), 1.0F);
  EXPECT_EQ(Tanh(-50.0F), -1.0F);
  EXPECT_EQ(Tanh(0.0F), 0.0F);
  EXPECT_TRUE(std::isnan(Tanh(std::nanf(""))));
}

// Every float of [2^-12, 8] (117 million): absolute error ≤ 5e-7, never
// above 1, never stepping back by more than 1e-6 (the rounding of
// x·P/Q: not monotone to the last bit, as no float tanh is); below 2^-12 the relative error ≤ 1e-6.
TEST(PortableFloatTest, TanhEveryFloatUpTo8WithinBoundNeverAboveOne) {
  const auto bits_of = [](float f) {
    std::uint32_t b = 0;
    std::memcpy(&b, &f, sizeof b);
    return b;
  };
  double worst = 0;
  float previous = 0.0F;
  double worst_drop = 0;
  std::uint64_t above_one = 0;
  for (std::uint32_t b = bits_of(0x1p-12F); b <= bits_of(8.0F); ++b) {
    float x = 0.0F;
    std::memcpy(&x, &b, sizeof x);
    const float y = Tanh(x);
    worst = std::fmax(worst, std::fabs(static_cast<double>(y) - std::tanh(static_cast<double>(x))));
    worst_drop = std::fmax(worst_drop, static_cast<double>(previous) - static_cast<double>(y));
    above_one += y > 1.0F ? 1 : 0;
    previous = y;
  }
  EXPECT_LT(worst, 5e-7);
  EXPECT_LE(worst_drop, 1e-6) << worst_drop;  // 5.4e-7 measured
  EXPECT_EQ(above_one, 0U);
  for (float x = 0x1p-12F; x > 1e-30F; x *= 0.71F) {
    EXPECT_NEAR(static_cast<double>(Tanh(x)) / std::tanh(static_cast<double>(x)), 1.0, 1e-6) << x;
  }
}

TEST(PortableFloatTest, SymmetriesHoldBitForBit) {
  for (float x : {0.1F, 0.7F, 1.3F, 2.0F, 3.14159F, 10.5F, 123.456F}) {
    EXPECT_EQ(Sin(-x), -Sin(x)) << x;
    EXPECT_EQ(Cos(-x), Cos(x)) << x;
    EXPECT_EQ(Tanh(-x), -Tanh(x)) << x;
  }
}

TEST(PortableFloatTest, ExpMatchesTheLibraryOnTheRangeTanhUses) {
  for (int i = 0; i <= 1800; ++i) {
    const float x = static_cast<float>(i) * 1e-2F;  // 0..18
    const double want = std::exp(static_cast<double>(x));
    EXPECT_NEAR(static_cast<double>(Exp(x)) / want, 1.0, 3e-7) << x;
  }
}

}  // namespace
}  // namespace hil::math::portable
