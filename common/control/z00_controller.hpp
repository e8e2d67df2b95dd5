// Z00 baseline (paper ref. [12], eq. (15)), read as in docs/paper_notes.md:
//
//   τ     = Y φ̂ − K_1 tanh(x̄) − K_2 tanh(ẋ)         (15a)  note: absolute ẋ
//   dφ̂/dt = proj(Ω),  Ω = −K_a Y (ẋ + ε tanh(x̄))     (15b), (15c)
//
// with Y = tanh(β ẋ) and φ̂ the scalar estimate of f_c, kept in [0, B] by the
// projection. Sampled-data: forward Euler of (15b) followed by the projection
// (a clamp onto [0, B], the discrete form of the projection operator).
#pragma once

#include "common/control/types.hpp"
#include "common/math/scalar_math.hpp"
#include "common/model/fields.hpp"

namespace hil::control {

template <typename S>
struct Z00Config {
  S k1;                 // K_1 [N·m]
  S k2;                 // K_2 [N·m]
  S k_a;                // K_a
  S epsilon;            // ε
  S beta;               // β [s/rad]
  S phi_max;            // B: projection bound on φ̂ [N·m]
  S phi0 = math::FromDouble<S>(0.0);

  // [controller.z00]; β is the [controller] table's. Rule: phi0 in [0, phi_max].
  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Range;
    using fields::Required;
    v(Required("k1", "N·m", Range::Positive(), "K_1: gain of tanh(x̄)"), s.k1...);
    v(Required("k2", "N·m", Range::Positive(), "K_2: gain of tanh(ẋ)"), s.k2...);
    v(Required("k_a", "", Range::Positive(), "K_a: adaptation gain"), s.k_a...);
    v(Required("epsilon", "", Range::Positive(), "ε of (15c)"), s.epsilon...);
    v(Required("phi_max", "N·m", Range::Positive(), "B: projection bound on φ̂"), s.phi_max...);
    v(fields::Optional("phi0", "N·m", Range::Any(), "φ̂(0), in [0, phi_max]"), s.phi0...);
    v(fields::FromParent("beta", "beta_s_rad", "s/rad", "β of the Coulomb model, known"),
      s.beta...);
  }

  template <typename To>
  [[nodiscard]] Z00Config<To> Cast() const {
    return fields::CastFields<Z00Config<To>>(*this);
  }
};

template <typename S>
struct Z00Output {
  S u_Nm;
  S phi_hat;            // estimate used for u
  S regressor;          // Y = tanh(β ẋ)
  S position_error_rad;
  S velocity_error_rad_s;
  StepStatus status;
};

template <typename S>
class Z00Controller {
 public:
  using Config = Z00Config<S>;
  struct State {
    S phi_hat;
  };

  explicit Z00Controller(const Config& config) : config_(config) { Reset(); }
  void Reset() { state_.phi_hat = config_.phi0; }

  [[nodiscard]] Z00Output<S> Step(const Measurement<S>& meas, const ReferenceSample<S>& ref,
                                  S dt_s) {
    Z00Output<S> out{};
    const bool ok = StepInputsValid(meas, ref, dt_s);
    if (!ok) {
      out.u_Nm = math::FromDouble<S>(0.0);
      out.phi_hat = state_.phi_hat;
      out.status = StepStatus::kRejectedInput;
      return out;
    }
    out.position_error_rad = meas.position_rad - ref.position_rad;
    out.velocity_error_rad_s = meas.velocity_rad_s - ref.velocity_rad_s;
    out.regressor = math::Tanh(config_.beta * meas.velocity_rad_s);
    out.phi_hat = state_.phi_hat;
    const S tanh_err = math::Tanh(out.position_error_rad);
    out.u_Nm = out.regressor * state_.phi_hat - config_.k1 * tanh_err -
               config_.k2 * math::Tanh(meas.velocity_rad_s);
    const S omega =
        -config_.k_a * out.regressor * (meas.velocity_rad_s + config_.epsilon * tanh_err);
    state_.phi_hat = math::Clamp(state_.phi_hat + dt_s * omega, math::FromDouble<S>(0.0),
                                 config_.phi_max);
    out.status = StepStatus::kOk;
    return out;
  }

  [[nodiscard]] const State& state() const { return state_; }
  [[nodiscard]] const Config& config() const { return config_; }

 private:
  Config config_;
  State state_;
};

}  // namespace hil::control
