// Scalar math for generic control code: one spelling for double, float and
// (in common/fixed/fixed_scalar_math.hpp) the Q-format fixed-point type.
//
// Generic code calls hil::math::Tanh(s), Sin, Cos, Abs, IsFinite, Clamp,
// FromDouble<S>(double) and ToDouble(s). This header covers the IEEE types
// only and never includes common/fixed/, so common/math/ has no dependency on
// the fixed-point library; the fixed overloads live next to the fixed type and
// are found by overload resolution once that header is included.
//
// Header-only, allocation-free, no exceptions; usable on Cortex-M4F (float
// maps to the single-precision std:: overloads, so no double promotion).
#pragma once

#include <cmath>
#include <type_traits>

namespace hil::math {

// ---- double --------------------------------------------------------------
[[nodiscard]] inline double Tanh(double x) { return std::tanh(x); }
[[nodiscard]] inline double Sin(double x) { return std::sin(x); }
[[nodiscard]] inline double Cos(double x) { return std::cos(x); }
[[nodiscard]] inline double Abs(double x) { return std::fabs(x); }
[[nodiscard]] inline double Sqrt(double x) { return std::sqrt(x); }
[[nodiscard]] inline bool IsFinite(double x) { return std::isfinite(x); }
[[nodiscard]] constexpr double ToDouble(double x) { return x; }

// ---- float (single-precision overloads: no promotion to double) ----------
[[nodiscard]] inline float Tanh(float x) { return std::tanh(x); }
[[nodiscard]] inline float Sin(float x) { return std::sin(x); }
[[nodiscard]] inline float Cos(float x) { return std::cos(x); }
[[nodiscard]] inline float Abs(float x) { return std::fabs(x); }
[[nodiscard]] inline float Sqrt(float x) { return std::sqrt(x); }
[[nodiscard]] inline bool IsFinite(float x) { return std::isfinite(x); }
[[nodiscard]] constexpr double ToDouble(float x) { return static_cast<double>(x); }

// FromDouble<S>(v): convert a double constant (gains, limits, dt) to scalar S.
// Primary template handles the IEEE types; the fixed type specializes it in
// common/fixed/fixed_scalar_math.hpp.
template <typename S>
struct FromDoubleImpl {
  static_assert(std::is_floating_point_v<S>,
                "FromDouble<S>: include common/fixed/fixed_scalar_math.hpp for "
                "the fixed-point type");
  [[nodiscard]] static constexpr S Convert(double v) { return static_cast<S>(v); }
};

template <typename S>
[[nodiscard]] constexpr S FromDouble(double v) {
  return FromDoubleImpl<S>::Convert(v);
}

// Clamp(x, lo, hi): lo <= hi is the caller's contract. Works for any scalar
// with operator< (double, float, Fixed). A NaN x is returned unchanged for the
// IEEE types (comparisons are false) - check IsFinite first where it matters.
template <typename S>
[[nodiscard]] constexpr S Clamp(const S& x, const S& lo, const S& hi) {
  return (x < lo) ? lo : ((hi < x) ? hi : x);
}

}  // namespace hil::math
