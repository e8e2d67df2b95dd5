// Single-precision sin, cos, tanh written in this project, so that a float
// controller computes the same bits on the host (glibc, x86-64 SSE) and on
// the Cortex-M4F (newlib, FPv4): libm's sinf/cosf/tanhf differ between the
// two in the last bit, which is enough to make a lockstep PIL run drift from
// hil-sim (a rounding step of Q16 or of the control law crossed differently).
//
// Determinism rests on three things, all checked by the build:
//  - only +, -, ×, / and conversions, each correctly rounded binary32 on both
//    targets (IEEE 754; no x87 excess precision on x86-64);
//  - no contraction of a·b + c into a fused multiply-add on either side
//    (-ffp-contract=off for every target, top-level CMakeLists.txt: FPv4
//    has VFMA and GCC contracts by default in C++);
//  - the same order of operations (the code below, one definition).
// Accuracy: Cephes' single-precision minimax polynomials (Moshier), within
// 2 ulp on the reduced ranges; sin/cos reduce by π/4 in three parts
// (Cody–Waite), good for |x| < 8192 rad (beyond, the result degrades
// gracefully; references here stay below ~300 rad). tanh: a rational
// approximation, see Tanh below. Exp: Cephes' expf (not used by the law).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace hil::math::portable {

namespace detail {

// Round to nearest integer, ties away from zero, without libm.
inline std::int32_t RoundToInt(float x) {
  return static_cast<std::int32_t>(x < 0.0F ? x - 0.5F : x + 0.5F);
}

// 2^n for n in [-126, 127], built from its bits (exact).
inline float Pow2(std::int32_t n) {
  const std::uint32_t bits = static_cast<std::uint32_t>(n + 127) << 23;
  float f = 0.0F;
  std::memcpy(&f, &bits, sizeof(f));
  return f;
}

// sin(r), cos(r) for |r| ≤ π/4 (Cephes sinf/cosf polynomials).
[[gnu::always_inline]] inline float SinPoly(float r) {
  const float z = r * r;
  return ((-1.9515295891E-4F * z + 8.3321608736E-3F) * z - 1.6666654611E-1F) * z * r + r;
}
[[gnu::always_inline]] inline float CosPoly(float r) {
  const float z = r * r;
  return ((2.443315711809948E-5F * z - 1.388731625493765E-3F) * z + 4.166664568298827E-2F) * z *
             z -
         0.5F * z + 1.0F;
}

// x reduced to r in [-π/4, π/4] with x = r + j·π/2... expressed as octant j
// (Cephes: j = round-up-to-even of x·4/π), r = x − j·π/4 in three parts.
[[gnu::always_inline]] inline float Reduce(float ax, std::uint32_t& octant) {
  auto j = static_cast<std::uint32_t>(ax * 1.27323954473516F);  // 4/π
  j += j & 1U;                                                    // even octant
  const auto y = static_cast<float>(j);
  octant = j & 7U;
  return ((ax - y * 0.78515625F) - y * 2.4187564849853515625E-4F) - y * 3.77489497744594108E-8F;
}

}  // namespace detail

// Inlined, so that a Sin and a Cos of one argument (the reference) share the
// reduction after common-subexpression elimination.
[[gnu::always_inline]] inline float Sin(float x) {
  const bool negative = x < 0.0F;
  std::uint32_t octant = 0;
  const float r = detail::Reduce(std::fabs(x), octant);
  bool flip = negative;
  if (octant >= 4) {
    flip = !flip;
    octant -= 4;
  }
  const float y = octant == 2 ? detail::CosPoly(r) : detail::SinPoly(r);
  return flip ? -y : y;
}

[[gnu::always_inline]] inline float Cos(float x) {
  std::uint32_t octant = 0;
  const float r = detail::Reduce(std::fabs(x), octant);
  bool flip = false;
  if (octant >= 4) {
    flip = true;
    octant -= 4;
  }
  if (octant >= 2) flip = !flip;
  const float y = octant == 2 ? detail::SinPoly(r) : detail::CosPoly(r);
  return flip ? -y : y;
}

// sin and cos of one angle given in turns, as the 32-bit binary fraction
// turns_q32 = frac(angle / 2π) · 2^32 (the angle is 2π · turns_q32 / 2^32 rad):
// one reduction for both, in integers and exact (the nearest quarter turn q,
// the rest in [−1/8, 1/8) turn), then Cephes' polynomials on r in [−π/4, π/4]
// as Sin/Cos above. The angle's resolution is 2^-32 turn (1.5e-9 rad); r is
// the rest converted to float and scaled (two roundings: within 1e-7 rad).
// For a phase that a caller keeps exactly in integers (the law's sinusoid
// reference: control/reference_sampler.hpp), so no float reduction of a
// large argument is needed. Within 2e-7 of double sin/cos (test).
struct SinCos {
  float sin;
  float cos;
};
[[gnu::always_inline]] inline SinCos SinCosOfTurns(std::uint32_t turns_q32) {
  const std::uint32_t biased = turns_q32 + (1U << 29);  // + 1/8 turn: q is biased's top 2 bits
  const std::uint32_t quarter = biased >> 30;           // nearest quarter turn, 0..3
  const auto rest = static_cast<std::int32_t>(biased & 0x3FFFFFFFU) - (1 << 29);  // [−2^29, 2^29)
  const float r = static_cast<float>(rest) * 1.46291807926715968e-9F;  // 2π / 2^32 [rad]
  const float s = detail::SinPoly(r);
  const float c = detail::CosPoly(r);
  // (sin, cos) of q quarter turns + r: (s, c), (c, −s), (−s, −c), (−c, s).
  const bool odd = (quarter & 1U) != 0;
  float sin_v = odd ? c : s;
  float cos_v = odd ? s : c;
  if ((quarter & 2U) != 0) sin_v = -sin_v;         // quarters 2, 3
  if (((quarter + 1U) & 2U) != 0) cos_v = -cos_v;  // quarters 1, 2
  return {sin_v, cos_v};
}

/// e^x for |x| ≤ 88 (Cephes expf polynomial after x = n·ln 2 + r).
inline float Exp(float x) {
  const std::int32_t n = detail::RoundToInt(x * 1.44269504088896341F);  // log2(e)
  const auto fn = static_cast<float>(n);
  const float r = (x - fn * 0.693359375F) - fn * -2.12194440E-4F;  // ln 2 in two parts
  const float z = r * r;
  const float p = ((((((1.9875691500E-4F * r + 1.3981999507E-3F) * r + 8.3334519073E-3F) * r +
                      4.1665795894E-2F) *
                         r +
                     1.6666665459E-1F) *
                        r +
                    5.0000001201E-1F) *
                       z +
                   r) +
                  1.0F;
  return p * detail::Pow2(n);
}

// tanh(x) = x·P(x²)/Q(x²) for |x| ≤ 7.9, ±1 beyond (NaN stays NaN): a
// rational fit made for this project (absolute error, Lawson-weighted least
// squares on [0, 7.9], coefficients rounded to float; docs/mcu.md). Max
// |Tanh(x) − tanh(x)| 4.6e-7 (~8 ulp of 1.0f; tests/control/
// portable_float_test.cpp checks < 5e-7 for every float of [2^-12, 8] and a
// relative 1e-6 below), |Tanh(x)| ≤ 1, odd bit for bit. 18 float operations
// and one division, inline: ~24 Cortex-M4F instructions with its constants,
// against ~26 and a call for the exp-based one it replaced (~60 on its exp
// path).
[[gnu::always_inline]] inline float Tanh(float x) {
  const float ax = std::fabs(x);  // exact: vabs.f32 on the M4F
  if (ax > 7.9F) return x < 0.0F ? -1.0F : 1.0F;  // 1 − tanh(7.9) = 2.8e-7
  const float z = x * x;
  const float p = ((1.14146551E-5F * z + 2.94850999E-3F) * z + 1.29226834E-1F) * z + 9.99999404E-1F;
  const float q =
      (((2.45723221E-7F * z + 2.38395151E-4F) * z + 2.38035060E-2F) * z + 4.62558031E-1F) * z + 1.0F;
  return x * p / q;
}

}  // namespace hil::math::portable
