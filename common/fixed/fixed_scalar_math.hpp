// hil::math::ScalarTraits for the fixed-point type: makes hil::math::Tanh,
// Sin, Cos, Abs, Sqrt, IsFinite, ToDouble, FromDouble<S>, MulAdd and Narrow
// work for hil::fixed::Fixed, so generic code in common/control/ compiles for
// double, float and fixed. Include this header (it brings q_format.hpp and
// fixed_math.hpp) wherever a Fixed instantiation of generic code is made.
//
// Accumulator: for an int32 format Q(F), the int64 format Q(2F) (Q16 -> Q32):
// MulAdd(acc, a, b) adds the exact product a*b, so integrator increments far
// below Q(F)'s resolution are kept. For an int64 format: the format itself.
#pragma once

#include <cstdint>

#include "common/fixed/fixed_math.hpp"
#include "common/fixed/q_format.hpp"
#include "common/math/scalar_math.hpp"

namespace hil::fixed::detail {

template <int F, typename S>
struct AccumulatorOf {
  using Type = Fixed<F, S>;
  static constexpr Type MulAdd(Type acc, Fixed<F, S> a, Fixed<F, S> b) { return acc + a * b; }
};
template <int F>
struct AccumulatorOf<F, int32_t> {
  using Type = Fixed<2 * F, int64_t>;
  static constexpr Type MulAdd(Type acc, Fixed<F, int32_t> a, Fixed<F, int32_t> b) {
    return acc + MulWide(a, b);
  }
};

}  // namespace hil::fixed::detail

namespace hil::math {

template <int F, typename St>
struct ScalarTraits<fixed::Fixed<F, St>> {
  using T = fixed::Fixed<F, St>;
  using Accumulator = typename fixed::detail::AccumulatorOf<F, St>::Type;

  [[nodiscard]] static constexpr T Tanh(T x) { return fixed::Tanh(x); }
  [[nodiscard]] static constexpr T Sin(T x) { return fixed::Sin(x); }
  [[nodiscard]] static constexpr T Cos(T x) { return fixed::Cos(x); }
  [[nodiscard]] static constexpr T Abs(T x) { return fixed::abs(x); }
  [[nodiscard]] static constexpr T Sqrt(T x) { return fixed::sqrt(x); }
  [[nodiscard]] static constexpr bool IsFinite(T) { return true; }
  [[nodiscard]] static constexpr double ToDouble(T x) { return x.ToDouble(); }
  [[nodiscard]] static constexpr T FromDouble(double v) { return T::FromDouble(v); }
  // raw / per_unit in Q(F): round to nearest (ties away from zero), saturate;
  // integer arithmetic only (one 64-bit division).
  [[nodiscard]] static constexpr T FromScaled(int32_t raw, int32_t per_unit) {
    const int64_t num = static_cast<int64_t>(raw) * (int64_t{1} << F);
    const int64_t half = per_unit / 2;
    const int64_t q = num >= 0 ? (num + half) / per_unit : -((-num + half) / per_unit);
    if (q >= static_cast<int64_t>(T::kMaxRaw)) return T::Max();
    if (q <= static_cast<int64_t>(T::kMinRaw)) return T::Min();
    return T::FromRaw(static_cast<St>(q));
  }
  // round(x · per_unit) half away from zero, clamped: x = raw · 2^-F exactly,
  // so this is the integer the double route (ToDouble, then protocol's
  // ToRaw) gives while |raw| · per_unit < 2^53.
  [[nodiscard]] static constexpr int64_t ToScaled(T x, int32_t per_unit, int64_t min,
                                                  int64_t max) {
    const int64_t raw = static_cast<int64_t>(x.raw());
    const uint64_t magnitude = static_cast<uint64_t>(raw < 0 ? -raw : raw) *
                               static_cast<uint64_t>(per_unit < 0 ? 0 : per_unit);
    const auto value = static_cast<int64_t>((magnitude + (uint64_t{1} << (F - 1))) >> F);
    const int64_t signed_value = raw < 0 ? -value : value;
    return signed_value < min ? min : (signed_value > max ? max : signed_value);
  }
  [[nodiscard]] static constexpr Accumulator MulAdd(Accumulator acc, T a, T b) {
    return fixed::detail::AccumulatorOf<F, St>::MulAdd(acc, a, b);
  }
  [[nodiscard]] static constexpr T Narrow(Accumulator acc) { return T::From(acc); }
};

}  // namespace hil::math
