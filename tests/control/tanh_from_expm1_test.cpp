// TanhFromExpm1 against the library's std::tanh, bit for bit: every branch
// (tiny, |x| < 1, |x| < 22, beyond, ±inf, ±0, NaN) and a dense log-spaced
// sweep over both signs.
#include "common/math/tanh_from_expm1.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace {

uint64_t BitsOf(double x) {
  uint64_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

TEST(TanhFromExpm1, EdgeValuesHaveTheLibrarysBits) {
  const double inf = std::numeric_limits<double>::infinity();
  const double values[] = {0.0,     -0.0,    0x1p-1074, 0x1p-56, 0x1p-55, 0x1.fffffffffffffp-56,
                           0.5,     1.0,     0x1.fffffffffffffp-1,     2.0,     21.999999,
                           22.0,    22.5,    700.0,   1e308,   inf};
  for (double v : values) {
    for (double x : {v, -v}) {
      EXPECT_EQ(BitsOf(hil::math::TanhFromExpm1(x)), BitsOf(std::tanh(x))) << x;
    }
  }
  EXPECT_TRUE(std::isnan(hil::math::TanhFromExpm1(std::nan(""))));
}

TEST(TanhFromExpm1, DenseSweepHasTheLibrarysBits) {
  // 2^-60 .. 2^6 in steps of about 2^(1/4100), each with its neighbour toward
  // 0 and both signs: every band.
  int mismatches = 0;
  for (double x = 0x1p-60; x < 64.0; x *= 1.000169 + 1e-9) {
    for (double y : {x, -x, std::nextafter(x, 0.0)}) {
      if (BitsOf(hil::math::TanhFromExpm1(y)) != BitsOf(std::tanh(y))) ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0);
}

}  // namespace
