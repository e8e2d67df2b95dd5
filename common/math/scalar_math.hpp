// Scalar math for generic control code: one spelling for double, float and
// the Q-format fixed-point type (common/fixed/fixed_scalar_math.hpp).
//
// Generic code calls hil::math::Tanh(s), Sin, Cos, Abs, Sqrt, IsFinite, Clamp,
// FromDouble<S>(double) and ToDouble(s).
//
// Why templates that forward to ScalarTraits<S> rather than plain overloads:
// a qualified call such as `math::Tanh(s)` inside a template only sees the
// overloads declared before the template's definition (no ADL for qualified
// names). Forwarding to a class template lets a later header (the fixed-point
// one) add a specialization, found at instantiation, whatever the include
// order. This header never includes common/fixed/, so common/math/ does not
// depend on the fixed-point library.
//
// ScalarTraits<S>::Accumulator is the type an integrator state should use when
// the per-step increments are far below the resolution of S (fixed point:
// wider format; double/float: S itself). MulAdd(acc, a, b) = acc + a·b with
// the product formed at the accumulator's resolution.
//
// Header-only, allocation-free, no exceptions; usable on Cortex-M4F (float
// maps to the single-precision std:: overloads, no promotion to double).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "common/math/portable_float.hpp"
#include "common/math/round_half_away.hpp"

namespace hil::math {

// Primary template: deliberately undefined. A missing specialization is a
// compile error naming ScalarTraits<S>; for the fixed-point type include
// common/fixed/fixed_scalar_math.hpp.
template <typename S>
struct ScalarTraits;

template <typename F>
struct IeeeScalarTraits {
  using Accumulator = F;
  [[nodiscard]] static F Tanh(F x) { return std::tanh(x); }
  [[nodiscard]] static F Sin(F x) { return std::sin(x); }
  [[nodiscard]] static F Cos(F x) { return std::cos(x); }
  [[nodiscard]] static F Abs(F x) { return std::fabs(x); }
  [[nodiscard]] static F Sqrt(F x) { return std::sqrt(x); }
  [[nodiscard]] static bool IsFinite(F x) { return std::isfinite(x); }
  [[nodiscard]] static constexpr double ToDouble(F x) { return static_cast<double>(x); }
  [[nodiscard]] static constexpr F FromDouble(double v) { return static_cast<F>(v); }
  // raw / per_unit (a wire field: raw integer, per_unit raw per physical
  // unit): in F itself (double: exactly protocol::FromRaw's value).
  [[nodiscard]] static constexpr F FromScaled(int32_t raw, int32_t per_unit) {
    return static_cast<F>(raw) / static_cast<F>(per_unit);
  }
  // round(x · per_unit) (half away from zero), clamped to [min, max]; not
  // finite -> clamp(0): protocol's ToRaw on static_cast<double>(x).
  [[nodiscard]] static int64_t ToScaled(F x, int32_t per_unit, int64_t min, int64_t max) {
    if (!std::isfinite(x)) return 0 < min ? min : (0 > max ? max : 0);
    const double scaled =
        RoundHalfAway(static_cast<double>(x) * static_cast<double>(per_unit));
    if (scaled < static_cast<double>(min)) return min;
    if (scaled > static_cast<double>(max)) return max;
    return static_cast<int64_t>(scaled);
  }
  [[nodiscard]] static constexpr Accumulator MulAdd(Accumulator acc, F a, F b) {
    return acc + a * b;
  }
  [[nodiscard]] static constexpr F Narrow(Accumulator acc) { return acc; }
};

template <>
struct ScalarTraits<double> : IeeeScalarTraits<double> {};
// float: the project's own sin/cos/tanh (portable_float.hpp), so the host
// and the Cortex-M4F compute the same bits (lockstep PIL = hil-sim).
template <>
struct ScalarTraits<float> : IeeeScalarTraits<float> {
  [[nodiscard, gnu::always_inline]] static float Tanh(float x) { return portable::Tanh(x); }
  // The same value as the double route above, in integers: x = ±m · 2^e
  // exactly (m < 2^24), m · per_unit < 2^44 is exact, and the shift rounds
  // half away from zero as std::round does on the (exact) double product.
  [[nodiscard]] static int64_t ToScaled(float x, int32_t per_unit, int64_t min, int64_t max) {
    if (!std::isfinite(x)) return 0 < min ? min : (0 > max ? max : 0);
    uint32_t bits = 0;
    std::memcpy(&bits, &x, sizeof bits);
    const bool negative = (bits >> 31) != 0;
    const int biased = static_cast<int>((bits >> 23) & 0xFFU);
    if (biased == 0 || per_unit <= 0) return IeeeScalarTraits<float>::ToScaled(x, per_unit, min, max);
    const uint64_t product = static_cast<uint64_t>((bits & 0x7FFFFFU) | 0x800000U) *
                             static_cast<uint64_t>(per_unit);   // < 2^55
    const int shift = 150 - biased;                              // x = m · 2^-shift
    uint64_t magnitude = 0;
    if (shift <= 0) {
      if (-shift >= 9) return negative ? min : max;             // >= 2^63: beyond any field
      magnitude = product << -shift;
    } else if (shift < 64) {
      magnitude = (product + (uint64_t{1} << (shift - 1))) >> shift;
    }
    const int64_t value = static_cast<int64_t>(magnitude);
    if (negative) return -value < min ? min : (-value > max ? max : -value);
    return value > max ? max : (value < min ? min : value);
  }
  [[nodiscard, gnu::always_inline]] static float Sin(float x) { return portable::Sin(x); }
  [[nodiscard, gnu::always_inline]] static float Cos(float x) { return portable::Cos(x); }
};

// The forwarders are always inlined (at -Os GCC otherwise keeps
// math::Tanh<float> as a call around the inline float tanh).
template <typename S>
[[nodiscard, gnu::always_inline]] inline S Tanh(const S& x) {
  return ScalarTraits<S>::Tanh(x);
}
template <typename S>
[[nodiscard, gnu::always_inline]] inline S Sin(const S& x) {
  return ScalarTraits<S>::Sin(x);
}
template <typename S>
[[nodiscard, gnu::always_inline]] inline S Cos(const S& x) {
  return ScalarTraits<S>::Cos(x);
}
template <typename S>
[[nodiscard]] inline S Abs(const S& x) {
  return ScalarTraits<S>::Abs(x);
}
template <typename S>
[[nodiscard]] inline S Sqrt(const S& x) {
  return ScalarTraits<S>::Sqrt(x);
}
// Always true for fixed point (every bit pattern is a number).
template <typename S>
[[nodiscard]] inline bool IsFinite(const S& x) {
  return ScalarTraits<S>::IsFinite(x);
}
template <typename S>
[[nodiscard]] constexpr double ToDouble(const S& x) {
  return ScalarTraits<S>::ToDouble(x);
}
// Convert a double constant (gain, limit, dt) to S. For fixed point: round to
// nearest, saturate, NaN -> 0. On the MCU call it at configuration time: on a
// single-precision FPU double arithmetic is software.
template <typename S>
[[nodiscard]] constexpr S FromDouble(double v) {
  return ScalarTraits<S>::FromDouble(v);
}
// A scaled integer (raw / per_unit, e.g. a position in 1e-6 rad) straight to
// S, without double arithmetic for float and fixed point (the MCU's decode).
template <typename S>
[[nodiscard]] constexpr S FromScaled(int32_t raw, int32_t per_unit) {
  return ScalarTraits<S>::FromScaled(raw, per_unit);
}
// S to a scaled integer: round(x · per_unit), clamped to [min, max], not
// finite -> clamp(0) — the wire encoding of a double, computed without
// double arithmetic for float and fixed point, to the same integer.
template <typename S>
[[nodiscard]] int64_t ToScaled(const S& x, int32_t per_unit, int64_t min, int64_t max) {
  return ScalarTraits<S>::ToScaled(x, per_unit, min, max);
}

template <typename S>
using Accumulator = typename ScalarTraits<S>::Accumulator;

// acc + a·b, the product kept at the accumulator's resolution.
template <typename S>
[[nodiscard]] constexpr Accumulator<S> MulAdd(const Accumulator<S>& acc, const S& a, const S& b) {
  return ScalarTraits<S>::MulAdd(acc, a, b);
}
// Accumulator -> S (round to nearest, saturate for fixed point).
template <typename S>
[[nodiscard]] constexpr S Narrow(const Accumulator<S>& acc) {
  return ScalarTraits<S>::Narrow(acc);
}

// Clamp(x, lo, hi): lo <= hi is the caller's contract. Works for any scalar
// with operator< (double, float, Fixed). A NaN x is returned unchanged for the
// IEEE types (comparisons are false): check IsFinite first where it matters.
template <typename S>
[[nodiscard]] constexpr S Clamp(const S& x, const S& lo, const S& hi) {
  return (x < lo) ? lo : ((hi < x) ? hi : x);
}

}  // namespace hil::math
