// Saturated PD with model feedforward: the SP-SD law without adaptation,
//
//   u = −σ_1(K_1 x̄) − σ_2(K_2 ẋ̄) + X·θ_nominal
//
// with θ_nominal a fixed guess of [m, f_v, f_c, α]. It shows what the
// adaptation buys: with exact θ_nominal and Δ = 1 it tracks like SP-SD; under
// loss of effectiveness or a wrong guess it cannot compensate.
#pragma once

#include "common/control/spsd_controller.hpp"

namespace hil::control {

template <typename S>
struct PdConfig {
  S k1;
  S k2;
  Saturation<S> sigma1;
  Saturation<S> sigma2;
  Vec4<S> theta_nominal = Vec4<S>::Zero();  // [kg·m², N·m·s/rad, N·m, N·m]
  S beta;
  model::RestoringForce<S> g;

  // [controller.pd]; β and g are the [controller] table's (shared by the laws).
  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    SaturatedPdFields(v, s...);
    v(fields::Optional("theta_nominal", "", fields::Range::Any(),
                       "θ_nominal: [m kg·m², f_v N·m·s/rad, f_c N·m, α N·m] of the feedforward"),
      s.theta_nominal...);
    KnownPlantFields(v, s...);
  }

  template <typename To>
  [[nodiscard]] PdConfig<To> Cast() const {
    return fields::CastFields<PdConfig<To>>(*this);
  }
};

template <typename S>
class PdController {
 public:
  using Config = PdConfig<S>;
  explicit PdController(const Config& config) : config_(config) {}
  void Reset() {}

  [[nodiscard]] SpsdOutput<S> Step(const Measurement<S>& meas, const ReferenceSample<S>& ref,
                                   S dt_s) {
    SpsdOutput<S> out{};
    // dt is unused by the law itself but checked like every Step() (types.hpp).
    const bool ok = StepInputsValid(meas, ref, dt_s);
    out.theta_hat = config_.theta_nominal;
    if (!ok) {
      out.u_Nm = math::FromDouble<S>(0.0);
      out.regressor = Vec4<S>::Zero();
      out.status = StepStatus::kRejectedInput;
      return out;
    }
    out.position_error_rad = meas.position_rad - ref.position_rad;
    out.velocity_error_rad_s = meas.velocity_rad_s - ref.velocity_rad_s;
    out.regressor = Regressor(config_.g, config_.beta, meas.position_rad, ref);
    out.position_term_Nm = config_.sigma1(config_.k1 * out.position_error_rad);
    out.velocity_term_Nm = config_.sigma2(config_.k2 * out.velocity_error_rad_s);
    out.u_Nm = -out.position_term_Nm - out.velocity_term_Nm +
               out.regressor.dot(config_.theta_nominal);
    out.status = StepStatus::kOk;
    return out;
  }

  [[nodiscard]] const Config& config() const { return config_; }

 private:
  Config config_;
};

}  // namespace hil::control
