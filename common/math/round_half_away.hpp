// Copyright the hil_bench authors.
//
// std::round without the library call, for the wire encodings (the protocol
// codec's ToRaw, the double control task's ToScaled): to nearest, ties away
// from zero, the same value as std::round up to the sign of a zero.
// MCU-safe, freestanding.
#pragma once

#include <cstdint>

namespace hil::math {

/// The integer part by truncation, then the fraction, which is exact for
/// |x| < 2^52, decides; at or beyond 2^52 (and for inf, NaN) x is returned
/// as it is, every such double being an integer already.
constexpr double RoundHalfAway(double x) {
  constexpr double kTwoTo52 = 4503599627370496.0;
  if (!(x < kTwoTo52 && x > -kTwoTo52)) return x;
  const double whole = static_cast<double>(static_cast<int64_t>(x));
  const double fraction = x - whole;
  if (fraction >= 0.5) return whole + 1.0;
  if (fraction <= -0.5) return whole - 1.0;
  return whole;
}

}  // namespace hil::math
