// Copyright the hil_bench authors.
//
// Double tanh inline, from expm1: the steps of the fdlibm tanh that glibc and
// newlib ship (s_tanh.c), on the same thresholds of the high word of |x|, so
// the same bits as their std::tanh without the call into tanh (the law takes
// seven a period, the plant's drive four). tests/math compares it with
// std::tanh over the whole range. MCU-safe: std::expm1 and std::fabs only.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace hil::math {

/// tanh(x), sign of x applied last: |x| < 2^-55: x(1 + x); |x| < 1:
/// −t/(t + 2), t = expm1(−2|x|); |x| < 22: 1 − 2/(t + 2), t = expm1(2|x|);
/// finite beyond: ±1; ±inf: 1/x ± 1 (±1); NaN: NaN.
[[gnu::always_inline]] inline double TanhFromExpm1(double x) {
  uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  const uint32_t high = static_cast<uint32_t>(bits >> 32) & 0x7FFFFFFFU;  // of |x|
  const bool negative = (bits >> 63) != 0;
  double z = 1.0;
  if (high < 0x3FF00000U) {  // |x| < 1
    if (high < 0x3C800000U) return x * (1.0 + x);  // |x| < 2^-55 (±0 stays ±0)
    const double t = std::expm1(-2.0 * std::fabs(x));
    z = -t / (t + 2.0);
  } else if (high < 0x40360000U) {  // |x| < 22
    const double t = std::expm1(2.0 * std::fabs(x));
    z = 1.0 - 2.0 / (t + 2.0);
  } else if (high >= 0x7FF00000U) {  // inf, NaN
    return negative ? 1.0 / x - 1.0 : 1.0 / x + 1.0;
  }
  return negative ? -z : z;
}

}  // namespace hil::math
