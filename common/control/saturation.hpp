// Saturation functions σ of the SP-SD law (paper Section III-A): bounded
// (|σ| ≤ M), strictly increasing, globally Lipschitz, σ(0) = 0. The bound M and
// the maximum slope σ'_M are exposed because the design conditions (7) and the
// input bound need them.
#pragma once

#include <cmath>
#include <cstdint>

#include "common/math/scalar_math.hpp"
#include "common/model/fields.hpp"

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

}  // namespace hil::control

template <>
struct hil::fields::EnumTable<hil::control::SaturationShape> {
  static constexpr const char* kType = "control::SaturationShape";
  static constexpr EnumName<control::SaturationShape> kNames[] = {
      {control::SaturationShape::kTanh, "tanh", "kTanh"},
      {control::SaturationShape::kLinearTanh, "linear_tanh", "kLinearTanh"},
  };
};

namespace hil::control {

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

  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Range;
    v(fields::Optional("shape", "", Range::Any(), "tanh: M·tanh(s); linear_tanh: linear up to c·M"),
      s.shape...);
    // > 0 for σ_1 and σ_2 (checked by the loader); 0 switches an estimate σ_aj off.
    v(fields::Required("bound", "N·m", Range::NonNegative(), "M: the bound of σ"), s.bound...);
    v(fields::Optional("knee", "", Range::Open(0.0, 1.0), "c: the knee")
          .When(fields::KeyOf(SaturationShape::kLinearTanh)),
      s.knee...);
  }

  template <typename To>
  [[nodiscard]] Saturation<To> Cast() const {
    return fields::CastFields<Saturation<To>>(*this);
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

[[nodiscard]] inline const char* ToString(SaturationShape s) { return fields::KeyOf(s); }

}  // namespace hil::control
