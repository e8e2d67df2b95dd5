// Saturation functions σ of the SP-SD law (paper Section III-A): bounded
// (|σ| ≤ M), strictly increasing, globally Lipschitz, σ(0) = 0. The bound M and
// the maximum slope σ'_M are exposed because the design conditions (7) and the
// input bound need them.
#pragma once

#include <cmath>
#include <cstdint>

#include "common/math/scalar_math.hpp"

namespace hil::control {

enum class SaturationShape : uint8_t {
  // σ(s) = M·tanh(s): the paper's choice everywhere. Max slope M at s = 0.
  kTanh = 0,
  // σ(s) = M·ψ(s) with ψ(s) = s on |s| ≤ c and
  // ψ(s) = sign(s)·(c + (1 − c)·tanh((|s| − c)/(1 − c))) beyond: exactly
  // linear (slope M) up to the knee c·M, then a C¹ tanh tail to ±M. Useful
  // when a linear PD region is wanted for small errors.
  kLinearTanh = 1,
};

template <typename S>
struct Saturation {
  SaturationShape shape = SaturationShape::kTanh;
  S bound = math::FromDouble<S>(1.0);  // M ≥ 0; M = 0 switches the term off
  S knee = math::FromDouble<S>(0.5);   // c ∈ (0, 1), kLinearTanh only

  [[nodiscard, gnu::always_inline]] S operator()(S s) const {
    if (shape == SaturationShape::kTanh) return bound * math::Tanh(s);
    const S one = math::FromDouble<S>(1.0);
    const S a = math::Abs(s);
    if (!(knee < a)) return bound * s;
    const S tail = one - knee;
    const S psi = knee + tail * math::Tanh((a - knee) / tail);
    return (s < math::FromDouble<S>(0.0)) ? -(bound * psi) : bound * psi;
  }

  // sup |σ(s)|.
  [[nodiscard]] S Bound() const { return bound; }
  // sup σ'(s): both shapes have slope M at their steepest.
  [[nodiscard]] S MaxSlope() const { return bound; }

  template <typename To>
  [[nodiscard]] Saturation<To> Cast() const {
    return Saturation<To>{shape, math::FromDouble<To>(math::ToDouble(bound)),
                          math::FromDouble<To>(math::ToDouble(knee))};
  }
};

// ∫₀^s σ(r) dr, in double (host-side analysis only: the Lyapunov check).
[[nodiscard]] inline double SaturationIntegral(const Saturation<double>& sat, double s) {
  const double a = std::fabs(s);
  // log(cosh(y)) without overflow for large |y|.
  auto log_cosh = [](double y) {
    const double ay = std::fabs(y);
    return ay + std::log1p(std::exp(-2.0 * ay)) - std::log(2.0);
  };
  if (sat.shape == SaturationShape::kTanh) return sat.bound * log_cosh(s);
  const double c = sat.knee;
  if (a <= c) return sat.bound * 0.5 * s * s;
  const double tail = 1.0 - c;
  return sat.bound * (0.5 * c * c + c * (a - c) + tail * tail * log_cosh((a - c) / tail));
}

[[nodiscard]] inline const char* ToString(SaturationShape s) {
  return s == SaturationShape::kTanh ? "tanh" : "linear_tanh";
}

}  // namespace hil::control
