// tanh, sin and cos for hil::fixed::Fixed, without floating point at run time.
//
// Both use a table in flash (constexpr, computed at compile time) and cubic
// Hermite interpolation between its nodes, in Q30 with 64-bit intermediates.
// The derivative at each node comes for free: tanh' = 1 - tanh^2, and
// sin' = cos, which is the quarter-wave sine table read backwards.
//
//  Tanh: table of tanh on [0, 8] at step h = 1/32 (257 x int32, 1028 B);
//        |x| >= 8 gives ±1 (1 - tanh(8) = 2.3e-7); odd symmetry.
//        Interpolation error <= h^4/384 * max|tanh''''| = 1.01e-8
//        (max|tanh''''| = 4.086 at x = 0.421).
//  Sin/Cos: argument reduced to turns with a 64-bit constant 2^64/(2*pi)
//        (exact to 2^-32 turn for every representable argument), quadrant
//        symmetry, quarter-wave table at step pi/128 (65 x int32, 260 B).
//        Interpolation error <= h^4/384 = 9.5e-10.
// Total error against the exact function of the represented argument:
// interpolation + ~1e-9 of Q30 table/arithmetic rounding + 1/2 LSB of the
// output format (Q16: 7.6e-6). tests/fixed/fixed_math_test.cpp measures it on
// dense sweeps; docs/fixed_point.md lists the measured figures.
#pragma once

#include <array>
#include <cstdint>

#include "common/fixed/q_format.hpp"

namespace hil::fixed {

namespace detail {

// ---- compile-time double helpers (only for building the tables) ----------
constexpr double kPi = 3.14159265358979323846264338327950288;

// e^-y for 0 <= y <= 16: Taylor series on y/32, then squared five times.
constexpr double ConstexprExpNeg(double y) {
  const double z = -y / 32.0;
  double term = 1.0;
  double sum = 1.0;
  for (int k = 1; k < 30; ++k) {
    term *= z / k;
    sum += term;
  }
  for (int k = 0; k < 5; ++k) sum *= sum;
  return sum;
}

constexpr double ConstexprTanh(double x) {  // x >= 0
  const double e = ConstexprExpNeg(2.0 * x);
  return (1.0 - e) / (1.0 + e);
}

constexpr double ConstexprSin(double x) {  // 0 <= x <= pi/2
  double term = x;
  double sum = x;
  for (int k = 1; k < 20; ++k) {
    term *= -x * x / ((2.0 * k) * (2.0 * k + 1.0));
    sum += term;
  }
  return sum;
}

constexpr int64_t kQ30One = int64_t{1} << 30;

constexpr int32_t ToQ30(double v) { return static_cast<int32_t>(v * 1073741824.0 + 0.5); }

// ---- tables -----------------------------------------------------------------
constexpr int kTanhStepLog2 = 5;                    // h = 1/32
constexpr int kTanhIntervals = 8 << kTanhStepLog2;  // [0, 8): 256 intervals

constexpr std::array<int32_t, kTanhIntervals + 1> MakeTanhTable() {
  std::array<int32_t, kTanhIntervals + 1> t{};
  for (int i = 0; i <= kTanhIntervals; ++i) {
    t[static_cast<size_t>(i)] = ToQ30(ConstexprTanh(i / 32.0));
  }
  return t;
}
inline constexpr std::array<int32_t, kTanhIntervals + 1> kTanhTableQ30 = MakeTanhTable();

constexpr int kSinIntervals = 64;  // per quarter turn: h = pi/128
constexpr std::array<int32_t, kSinIntervals + 1> MakeSinTable() {
  std::array<int32_t, kSinIntervals + 1> t{};
  for (int i = 0; i <= kSinIntervals; ++i) {
    t[static_cast<size_t>(i)] = ToQ30(ConstexprSin(i * (kPi / 2.0) / kSinIntervals));
  }
  return t;
}
inline constexpr std::array<int32_t, kSinIntervals + 1> kSinTableQ30 = MakeSinTable();
// Node spacing in radians, Q30.
constexpr int64_t kSinStepQ30 = ToQ30((kPi / 2.0) / kSinIntervals);
// round(2^64 / (2*pi)): radians -> turns. 2^64/(2 pi) = 2935890503282001226.8
constexpr uint64_t kTurnsPerRadQ64 = 2935890503282001227u;

// ---- Q30 helpers -------------------------------------------------------------
// (a * b) / 2^30, rounded to nearest (ties away from zero). |a|,|b| < 2^33.
constexpr int64_t MulQ30(int64_t a, int64_t b) {
  const bool negative = (a < 0) != (b < 0);
  const uint64_t p = Magnitude(a) * Magnitude(b);
  const int64_t m = static_cast<int64_t>((p + (uint64_t{1} << 29)) >> 30);
  return negative ? -m : m;
}

// Cubic Hermite on one interval: values y0, y1, slopes times the node step
// a = h*f'(x0), b = h*f'(x1), position t in [0, 1): all Q30.
constexpr int64_t HermiteQ30(int64_t y0, int64_t y1, int64_t a, int64_t b, int64_t t) {
  const int64_t d = y1 - y0;
  const int64_t c2 = 3 * d - 2 * a - b;
  const int64_t c3 = a + b - 2 * d;
  return y0 + MulQ30(t, a + MulQ30(t, c2 + MulQ30(t, c3)));
}

// |x| in Q(kOut) for a magnitude m in Q(F), rounded; caller keeps it in range.
template <int F, int kOut>
constexpr uint64_t Rescale(uint64_t m) {
  if constexpr (F <= kOut) {
    return m << (kOut - F);
  } else {
    return (m + (uint64_t{1} << (F - kOut - 1))) >> (F - kOut);
  }
}

// tanh(|x|) in Q30 for |x| < 8 given as Q35 (i.e. grid coordinate |x|*32 in Q30).
constexpr int64_t TanhQ30FromQ35(uint64_t g) {
  const size_t i = static_cast<size_t>(g >> 30);
  // Rounding of an |x| just below 8 (formats with F > 35) can land on the end.
  if (i >= static_cast<size_t>(kTanhIntervals)) return kQ30One;
  const int64_t t = static_cast<int64_t>(g & (kQ30One - 1));
  const int64_t y0 = kTanhTableQ30[i];
  const int64_t y1 = kTanhTableQ30[i + 1];
  // h * (1 - y^2) with h = 2^-5.
  const int64_t a = (kQ30One - MulQ30(y0, y0)) >> kTanhStepLog2;
  const int64_t b = (kQ30One - MulQ30(y1, y1)) >> kTanhStepLog2;
  return HermiteQ30(y0, y1, a, b, t);
}

// sin(2*pi*phase) in Q30, phase in Q32 turns (any uint32 value).
constexpr int64_t SinQ30FromTurnsQ32(uint32_t phase) {
  const uint32_t quadrant = phase >> 30;
  uint32_t r = phase & 0x3FFFFFFFu;        // position in the quadrant, Q30 of a quarter
  if (quadrant & 1u) r = 0x40000000u - r;  // mirror: sin(pi/2 + q) = sin(pi/2 - q)
  int64_t s = 0;
  const size_t i = static_cast<size_t>(r >> 24);  // 64 intervals per quarter
  if (i >= static_cast<size_t>(kSinIntervals)) {
    s = kSinTableQ30[kSinIntervals];
  } else {
    const int64_t t = static_cast<int64_t>(r & 0x00FFFFFFu) << 6;  // Q30
    const int64_t y0 = kSinTableQ30[i];
    const int64_t y1 = kSinTableQ30[i + 1];
    const int64_t a = MulQ30(kSinStepQ30, kSinTableQ30[kSinIntervals - i]);      // h*cos
    const int64_t b = MulQ30(kSinStepQ30, kSinTableQ30[kSinIntervals - i - 1]);  // h*cos
    s = HermiteQ30(y0, y1, a, b, t);
  }
  return (quadrant & 2u) ? -s : s;
}

// Phase of |x| radians in Q32 turns (mod one turn).
template <int F>
constexpr uint32_t TurnsQ32(uint64_t m) {
  const U128 p = MulU64(m, kTurnsPerRadQ64);  // turns * 2^(F+64)
  return static_cast<uint32_t>(Shr(p, F + 32).lo & 0xFFFFFFFFu);
}

template <int F, typename S>
constexpr Fixed<F, S> FromQ30(int64_t v) {
  return Fixed<F, S>::From(Fixed<30, int64_t>::FromRaw(v));
}

}  // namespace detail

// tanh(x): odd, |result| <= 1, error bound in the header comment.
template <int F, typename S>
[[nodiscard]] constexpr Fixed<F, S> Tanh(Fixed<F, S> x) {
  using T = Fixed<F, S>;
  const bool negative = x.raw() < 0;
  const uint64_t m = detail::Magnitude(x.raw());
  if constexpr (T::kIntBits > 3) {
    if (m >= (uint64_t{8} << F)) return negative ? -T::One() : T::One();
  }
  const int64_t y = detail::TanhQ30FromQ35(detail::Rescale<F, 35>(m));
  return detail::FromQ30<F, S>(negative ? -y : y);
}

template <int F, typename S>
[[nodiscard]] constexpr Fixed<F, S> Sin(Fixed<F, S> x) {
  const uint64_t m = detail::Magnitude(x.raw());
  const int64_t s = detail::SinQ30FromTurnsQ32(detail::TurnsQ32<F>(m));
  return detail::FromQ30<F, S>(x.raw() < 0 ? -s : s);
}

template <int F, typename S>
[[nodiscard]] constexpr Fixed<F, S> Cos(Fixed<F, S> x) {
  const uint64_t m = detail::Magnitude(x.raw());
  // cos(x) = sin(|x| + pi/2): a quarter turn is 2^30 in Q32.
  const uint32_t phase = detail::TurnsQ32<F>(m) + 0x40000000u;
  return detail::FromQ30<F, S>(detail::SinQ30FromTurnsQ32(phase));
}

}  // namespace hil::fixed
