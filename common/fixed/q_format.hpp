// Q-format fixed-point numbers: hil::fixed::Fixed<FracBits, Storage>.
//
// value = raw / 2^FracBits, raw a two's-complement Storage (int32_t or
// int64_t). Range [-2^(N-1-F), 2^(N-1-F) - 2^-F], resolution 2^-F (N = bits of
// Storage). The formats the project uses and why are in docs/fixed_point.md:
//   Q16 = Fixed<16, int32_t>: signals (Q15.16, ±32768, 1.5e-5)
//   Q32 = Fixed<32, int64_t>: integrator states / wide controller scalar
//         (Q31.32, ±2.1e9, 2.3e-10)
//
// Arithmetic rules (every operation, no exceptions):
//  - +, -, *, / and unary minus saturate to [lowest(), highest()]: overflow is
//    never undefined behaviour and never wraps.
//  - * and / round to nearest, ties away from zero (so -(a*b) == (-a)*b).
//  - x / 0 saturates to highest()/lowest() by the sign of x; 0 / 0 = 0.
//  - FromDouble/FromFloat round to nearest, saturate, and map NaN to 0.
// Intermediates: int32 storage multiplies in 64 bits (one UMULL on Cortex-M);
// int64 storage multiplies through a portable 64x64->128 product built from
// 32-bit halves (no __int128: it does not exist on 32-bit ARM).
//
// Eigen: NumTraits is specialized below, and abs/sqrt/isfinite/... are free
// functions in hil::fixed (found by ADL from Eigen's numext), so
// Eigen::Matrix<Fixed<...>, N, M> supports +, -, cwiseProduct, dot, scalar
// multiply, cwiseMin/Max, cwiseAbs and norm.
//
// Header-only, constexpr, allocation-free, builds with -fno-exceptions
// -fno-rtti for Cortex-M4F.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace hil::fixed {

namespace detail {

// Unsigned 128-bit value for the int64 format's products and quotients.
struct U128 {
  uint64_t hi;
  uint64_t lo;
};

// Full 64x64 -> 128 unsigned product from four 32x32 -> 64 products.
[[nodiscard]] constexpr U128 MulU64(uint64_t a, uint64_t b) {
  const uint64_t a_lo = a & 0xFFFFFFFFu;
  const uint64_t a_hi = a >> 32;
  const uint64_t b_lo = b & 0xFFFFFFFFu;
  const uint64_t b_hi = b >> 32;
  const uint64_t ll = a_lo * b_lo;
  const uint64_t lh = a_lo * b_hi;
  const uint64_t hl = a_hi * b_lo;
  const uint64_t hh = a_hi * b_hi;
  // Middle column: carry-safe sum of the cross terms and the high half of ll.
  const uint64_t mid = (ll >> 32) + (lh & 0xFFFFFFFFu) + (hl & 0xFFFFFFFFu);
  return U128{hh + (lh >> 32) + (hl >> 32) + (mid >> 32), (mid << 32) | (ll & 0xFFFFFFFFu)};
}

[[nodiscard]] constexpr U128 Add(U128 a, uint64_t b) {
  const uint64_t lo = a.lo + b;
  return U128{a.hi + (lo < a.lo ? 1u : 0u), lo};
}

// Logical right shift by 0 <= s < 128.
[[nodiscard]] constexpr U128 Shr(U128 a, int s) {
  if (s == 0) return a;
  if (s >= 64) return U128{0, a.hi >> (s - 64)};
  return U128{a.hi >> s, (a.lo >> s) | (a.hi << (64 - s))};
}

// Left shift by 0 <= s < 128 (bits shifted out are lost; callers ensure none).
[[nodiscard]] constexpr U128 Shl(U128 a, int s) {
  if (s == 0) return a;
  if (s >= 64) return U128{a.lo << (s - 64), 0};
  return U128{(a.hi << s) | (a.lo >> (64 - s)), a.lo << s};
}

// (n / d) rounded to nearest (ties up), saturated to 2^64 - 1; d != 0.
// Binary long division: slow (one bit per iteration) but exact and constexpr;
// only the int64 format's division uses it, with a 64-bit fast path.
[[nodiscard]] constexpr uint64_t DivRoundU128(U128 n, uint64_t d) {
  if (n.hi == 0) {
    const uint64_t q = n.lo / d;
    const uint64_t r = n.lo % d;
    return (r >= d - r) ? ((q == UINT64_MAX) ? q : q + 1) : q;
  }
  if (n.hi >= d) return UINT64_MAX;  // quotient needs more than 64 bits
  uint64_t rem = n.hi;               // invariant: rem < d
  uint64_t q = 0;
  for (int i = 63; i >= 0; --i) {
    const bool top = (rem >> 63) != 0;
    rem = (rem << 1) | ((n.lo >> i) & 1u);
    q <<= 1;
    if (top || rem >= d) {
      rem -= d;
      q |= 1u;
    }
  }
  return (rem >= d - rem) ? ((q == UINT64_MAX) ? q : q + 1) : q;
}

// floor(sqrt(n)) for a 128-bit n (bitwise, 64 iterations), rounded to nearest.
[[nodiscard]] constexpr uint64_t SqrtRoundU128(U128 n) {
  // Work on (hi, lo) with the classic digit-by-digit method.
  U128 rem{0, 0};
  uint64_t root = 0;
  for (int i = 63; i >= 0; --i) {
    // Bring down the next two bits of n.
    const U128 two = Shr(n, 2 * i);
    rem = Shl(rem, 2);
    rem.lo |= two.lo & 3u;
    // trial = 4*root + 1 (fits: root < 2^63 while bits remain)
    const U128 trial = Add(Shl(U128{0, root}, 2), 1);
    root <<= 1;
    const bool ge = (rem.hi > trial.hi) || (rem.hi == trial.hi && rem.lo >= trial.lo);
    if (ge) {
      const uint64_t lo = rem.lo - trial.lo;
      const uint64_t borrow = (rem.lo < trial.lo) ? 1u : 0u;
      rem = U128{rem.hi - trial.hi - borrow, lo};
      root |= 1u;
    }
  }
  // Round: sqrt(n) >= root + 0.5  <=>  n - root^2 > root  <=> rem > root.
  const bool up = rem.hi != 0 || rem.lo > root;
  return (up && root != UINT64_MAX) ? root + 1 : root;
}

// |v| as unsigned (well defined for the most negative value).
[[nodiscard]] constexpr uint64_t Magnitude(int64_t v) {
  return v < 0 ? uint64_t{0} - static_cast<uint64_t>(v) : static_cast<uint64_t>(v);
}

}  // namespace detail

template <int FracBits, typename Storage = int32_t>
class Fixed {
  static_assert(std::is_same_v<Storage, int32_t> || std::is_same_v<Storage, int64_t>,
                "Fixed: Storage must be int32_t or int64_t");
  static constexpr int kStorageBits = std::numeric_limits<Storage>::digits + 1;
  static_assert(FracBits >= 0 && FracBits <= kStorageBits - 2,
                "Fixed: FracBits in [0, bits-2] (at least one integer bit for +-1)");

 public:
  using StorageType = Storage;
  static constexpr int kFracBits = FracBits;
  static constexpr int kIntBits = kStorageBits - 1 - FracBits;  // excluding sign
  static constexpr Storage kMaxRaw = std::numeric_limits<Storage>::max();
  static constexpr Storage kMinRaw = std::numeric_limits<Storage>::min();

  constexpr Fixed() = default;  // zero
  // Integers: exact, saturating. Explicit: no silent mixing in expressions.
  constexpr explicit Fixed(int v) : raw_(FromInt(v)) {}
  constexpr explicit Fixed(double v) : raw_(FromDouble(v).raw_) {}
  constexpr explicit Fixed(float v) : raw_(FromFloat(v).raw_) {}

  [[nodiscard]] static constexpr Fixed FromRaw(Storage raw) {
    Fixed f;
    f.raw_ = raw;
    return f;
  }
  [[nodiscard]] constexpr Storage raw() const { return raw_; }

  [[nodiscard]] static constexpr Fixed Max() { return FromRaw(kMaxRaw); }
  [[nodiscard]] static constexpr Fixed Min() { return FromRaw(kMinRaw); }
  [[nodiscard]] static constexpr Fixed Epsilon() { return FromRaw(1); }  // 2^-F
  [[nodiscard]] static constexpr Fixed One() { return FromRaw(Storage{1} << FracBits); }

  // Round to nearest (ties away from zero), saturate; NaN -> 0.
  [[nodiscard]] static constexpr Fixed FromDouble(double v) {
    if (!(v == v)) return Fixed{};
    const double scaled = v * kScaleD;
    if (scaled >= kLimitD) return Max();
    if (scaled <= -kLimitD) return Min();
    const double r = scaled < 0.0 ? scaled - 0.5 : scaled + 0.5;
    // |r| may round up to exactly 2^(N-1) here; clamp before converting.
    if (r >= kLimitD) return Max();
    if (r <= -kLimitD) return Min();
    return FromRaw(static_cast<Storage>(r));  // truncation of r == rounding of scaled
  }
  // Same, in single precision only (no double arithmetic on the Cortex-M4F).
  [[nodiscard]] static constexpr Fixed FromFloat(float v) {
    if (!(v == v)) return Fixed{};
    const float scaled = v * kScaleF;
    if (scaled >= kLimitF) return Max();
    if (scaled <= -kLimitF) return Min();
    const float r = scaled < 0.0f ? scaled - 0.5f : scaled + 0.5f;
    if (r >= kLimitF) return Max();
    if (r <= -kLimitF) return Min();
    return FromRaw(static_cast<Storage>(r));
  }
  [[nodiscard]] constexpr double ToDouble() const {
    return static_cast<double>(raw_) * (1.0 / kScaleD);
  }
  [[nodiscard]] constexpr float ToFloat() const {
    return static_cast<float>(raw_) * (1.0f / kScaleF);
  }
  constexpr explicit operator double() const { return ToDouble(); }
  constexpr explicit operator float() const { return ToFloat(); }

  // Conversion from another Q format: round to nearest, saturate.
  template <int F2, typename S2>
  [[nodiscard]] static constexpr Fixed From(Fixed<F2, S2> other) {
    const int64_t v = static_cast<int64_t>(other.raw());
    if constexpr (FracBits >= F2) {
      constexpr int kShift = FracBits - F2;
      if constexpr (kShift >= 63) {
        return v == 0 ? Fixed{} : (v > 0 ? Max() : Min());
      } else {
        constexpr int64_t kFactor = int64_t{1} << kShift;
        // Division truncates toward zero, exact for the power-of-two minimum.
        if (v > static_cast<int64_t>(kMaxRaw) / kFactor) return Max();
        if (v < static_cast<int64_t>(kMinRaw) / kFactor) return Min();
        return FromRaw(static_cast<Storage>(v * kFactor));
      }
    } else {
      constexpr int kShift = F2 - FracBits;
      const uint64_t half = uint64_t{1} << (kShift - 1);
      const uint64_t m = detail::Magnitude(v);
      // m + half cannot overflow: m <= 2^63, half <= 2^62.
      return FromMagnitude(v < 0, (m + half) >> kShift);
    }
  }

  // ---- arithmetic (saturating) ---------------------------------------------
  [[nodiscard]] friend constexpr Fixed operator+(Fixed a, Fixed b) {
    Storage r{};
    if (__builtin_add_overflow(a.raw_, b.raw_, &r)) return b.raw_ > 0 ? Max() : Min();
    return FromRaw(r);
  }
  [[nodiscard]] friend constexpr Fixed operator-(Fixed a, Fixed b) {
    Storage r{};
    if (__builtin_sub_overflow(a.raw_, b.raw_, &r)) return b.raw_ < 0 ? Max() : Min();
    return FromRaw(r);
  }
  [[nodiscard]] constexpr Fixed operator-() const {
    return raw_ == kMinRaw ? Max() : FromRaw(static_cast<Storage>(-raw_));
  }
  [[nodiscard]] constexpr Fixed operator+() const { return *this; }

  [[nodiscard]] friend constexpr Fixed operator*(Fixed a, Fixed b) {
    const bool negative = (a.raw_ < 0) != (b.raw_ < 0);
    const uint64_t ma = detail::Magnitude(a.raw_);
    const uint64_t mb = detail::Magnitude(b.raw_);
    if constexpr (kStorageBits == 32) {
      // |a|,|b| <= 2^31: the product fits in 64 bits (UMULL).
      const uint64_t p = static_cast<uint64_t>(static_cast<uint32_t>(ma)) *
                         static_cast<uint64_t>(static_cast<uint32_t>(mb));
      if constexpr (FracBits == 0) {
        return FromMagnitude(negative, p);
      } else {
        // p <= 2^62, + 2^(F-1) cannot overflow.
        return FromMagnitude(negative, (p + (uint64_t{1} << (FracBits - 1))) >> FracBits);
      }
    } else {
      detail::U128 p = detail::MulU64(ma, mb);
      if constexpr (FracBits > 0) {
        p = detail::Shr(detail::Add(p, uint64_t{1} << (FracBits - 1)), FracBits);
      }
      // p.hi != 0 means |result| >= 2^64: saturate.
      return p.hi != 0 ? (negative ? Min() : Max()) : FromMagnitude(negative, p.lo);
    }
  }

  [[nodiscard]] friend constexpr Fixed operator/(Fixed a, Fixed b) {
    const bool negative = (a.raw_ < 0) != (b.raw_ < 0);
    if (b.raw_ == 0) {
      if (a.raw_ == 0) return Fixed{};
      return a.raw_ > 0 ? Max() : Min();
    }
    const uint64_t ma = detail::Magnitude(a.raw_);
    const uint64_t mb = detail::Magnitude(b.raw_);
    if constexpr (kStorageBits == 32) {
      // ma <= 2^31, F <= 30: ma << F < 2^62.
      const uint64_t n = ma << FracBits;
      const uint64_t q = n / mb;
      const uint64_t r = n % mb;
      return FromMagnitude(negative, (r >= mb - r) ? q + 1 : q);
    } else {
      const detail::U128 n = detail::Shl(detail::U128{0, ma}, FracBits);
      return FromMagnitude(negative, detail::DivRoundU128(n, mb));
    }
  }

  constexpr Fixed& operator+=(Fixed o) { return *this = *this + o; }
  constexpr Fixed& operator-=(Fixed o) { return *this = *this - o; }
  constexpr Fixed& operator*=(Fixed o) { return *this = *this * o; }
  constexpr Fixed& operator/=(Fixed o) { return *this = *this / o; }

  // ---- comparisons ---------------------------------------------------------
  [[nodiscard]] friend constexpr bool operator==(Fixed a, Fixed b) { return a.raw_ == b.raw_; }
  [[nodiscard]] friend constexpr bool operator!=(Fixed a, Fixed b) { return a.raw_ != b.raw_; }
  [[nodiscard]] friend constexpr bool operator<(Fixed a, Fixed b) { return a.raw_ < b.raw_; }
  [[nodiscard]] friend constexpr bool operator<=(Fixed a, Fixed b) { return a.raw_ <= b.raw_; }
  [[nodiscard]] friend constexpr bool operator>(Fixed a, Fixed b) { return a.raw_ > b.raw_; }
  [[nodiscard]] friend constexpr bool operator>=(Fixed a, Fixed b) { return a.raw_ >= b.raw_; }

  // Saturating conversion of a sign and magnitude to this format.
  [[nodiscard]] static constexpr Fixed FromMagnitude(bool negative, uint64_t m) {
    constexpr uint64_t kMaxMag = static_cast<uint64_t>(kMaxRaw);
    if (negative) {
      if (m > kMaxMag) return Min();  // includes |min| itself: exactly Min()
      return FromRaw(static_cast<Storage>(-static_cast<Storage>(m)));
    }
    return m > kMaxMag ? Max() : FromRaw(static_cast<Storage>(m));
  }

 private:
  static constexpr double kScaleD = static_cast<double>(int64_t{1} << FracBits);
  static constexpr float kScaleF = static_cast<float>(int64_t{1} << FracBits);
  // 2^(N-1): first scaled value outside the range (exact in double and float).
  static constexpr double kLimitD = static_cast<double>(uint64_t{1} << (kStorageBits - 1));
  static constexpr float kLimitF = static_cast<float>(uint64_t{1} << (kStorageBits - 1));

  static constexpr Storage FromInt(int v) {
    if constexpr (kIntBits >= 32) {
      return static_cast<Storage>(static_cast<int64_t>(v) * (int64_t{1} << FracBits));
    } else {
      constexpr int64_t kHi = int64_t{1} << kIntBits;  // first integer out of range
      if (v >= kHi) return kMaxRaw;
      if (v < -kHi) return kMinRaw;
      return static_cast<Storage>(static_cast<int64_t>(v) * (int64_t{1} << FracBits));
    }
  }

  Storage raw_ = 0;
};

// Exact widening product: Q(F1) x Q(F2) in int32 -> Q(F1+F2) in int64. This is
// how an int32 signal feeds an int64 accumulator without losing the LSBs
// (e.g. Q16 x Q16 -> Q32: per-step integrator increments of 1e-7 survive).
template <int F1, int F2>
[[nodiscard]] constexpr Fixed<F1 + F2, int64_t> MulWide(Fixed<F1, int32_t> a,
                                                        Fixed<F2, int32_t> b) {
  return Fixed<F1 + F2, int64_t>::FromRaw(static_cast<int64_t>(a.raw()) *
                                          static_cast<int64_t>(b.raw()));
}

// ---- free functions (found by ADL, used by Eigen's numext and by users) ----
template <int F, typename S>
[[nodiscard]] constexpr Fixed<F, S> abs(Fixed<F, S> x) {
  return x < Fixed<F, S>{} ? -x : x;
}
template <int F, typename S>
[[nodiscard]] constexpr Fixed<F, S> abs2(Fixed<F, S> x) {
  return x * x;
}
// sqrt, rounded to nearest; negative arguments give 0 (no NaN in fixed point).
template <int F, typename S>
[[nodiscard]] constexpr Fixed<F, S> sqrt(Fixed<F, S> x) {
  if (x.raw() <= 0) return Fixed<F, S>{};
  // sqrt(raw / 2^F) * 2^F = sqrt(raw * 2^F).
  const detail::U128 n = detail::Shl(detail::U128{0, static_cast<uint64_t>(x.raw())}, F);
  return Fixed<F, S>::FromMagnitude(false, detail::SqrtRoundU128(n));
}
template <int F, typename S>
[[nodiscard]] constexpr bool isfinite(Fixed<F, S>) {
  return true;
}
template <int F, typename S>
[[nodiscard]] constexpr bool isnan(Fixed<F, S>) {
  return false;
}
template <int F, typename S>
[[nodiscard]] constexpr bool isinf(Fixed<F, S>) {
  return false;
}
template <int F, typename S>
[[nodiscard]] constexpr Fixed<F, S> conj(Fixed<F, S> x) {
  return x;
}
template <int F, typename S>
[[nodiscard]] constexpr Fixed<F, S> real(Fixed<F, S> x) {
  return x;
}
template <int F, typename S>
[[nodiscard]] constexpr Fixed<F, S> imag(Fixed<F, S>) {
  return Fixed<F, S>{};
}

// The project's formats (docs/fixed_point.md).
using Q16 = Fixed<16, int32_t>;  // Q15.16 signals: ±32768, resolution 1.53e-5
using Q32 = Fixed<32, int64_t>;  // Q31.32 wide: ±2.15e9, resolution 2.33e-10

// The controller's fixed-point scalar on the MCU and in hil-firmware/hil-sim
// "--scalar fixed": Q15.16 signals (32-bit multiplies), with the SP-SD
// integrator φ̂ kept in the Q32 accumulator (math::Accumulator<Q16>), see
// docs/fixed_point.md.
using ControlFixed = Q16;

}  // namespace hil::fixed

namespace Eigen {

template <int F, typename S>
struct NumTraits<hil::fixed::Fixed<F, S>> {
  using Self = hil::fixed::Fixed<F, S>;
  using Real = Self;
  using NonInteger = Self;
  using Literal = Self;
  using Nested = Self;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 2,                         // add + overflow check
    MulCost = (sizeof(S) == 4) ? 4 : 16  // int64: four 32x32 products + carries
  };
  static constexpr Self epsilon() { return Self::Epsilon(); }
  // Relative tolerance for isApprox & co.: about half the fraction bits.
  static constexpr Self dummy_precision() { return Self::FromRaw(S{1} << (F - F / 2)); }
  static constexpr Self highest() { return Self::Max(); }
  static constexpr Self lowest() { return Self::Min(); }
  static constexpr Self infinity() { return Self::Max(); }
  static constexpr Self quiet_NaN() { return Self{}; }
  static constexpr int digits() { return std::numeric_limits<S>::digits; }
  // Decimal digits of the fraction: floor(F * log10(2)).
  static constexpr int digits10() { return (F * 30103) / 100000; }
  static constexpr int max_digits10() { return digits10() + 2; }
  static constexpr int min_exponent() { return -F; }
  static constexpr int max_exponent() { return Self::kIntBits; }
};

}  // namespace Eigen
