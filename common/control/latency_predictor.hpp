// Latency compensation (beyond the paper, off by default): the command
// computed from the sample x(t_k) acts on the plant only at t_k + L (transport
// and compute). Before the law, the measurement is predicted forward by L,
//
//   x_p = x + ẋ·L + ½·ẍ·L²,   ẋ_p = ẋ + ẍ·L,   ẍ ≈ (ẋ_k − ẋ_{k−1}) / T,
//
// and the law is evaluated against the reference at t_k + L (control_law.hpp).
// Kinematic, not model-based: ẍ measured from the last two velocity samples
// already contains the held command's effect and every real force of the
// plant, while eq. (1) with θ̂ would predict with the estimates, which are far
// from θ*/Δ during the transient and after a Δ fault (exactly when a wrong
// prediction hurts). Over L ≲ T the kinematic error is O(ẍ̇·L³), below the
// State's quantisation at the examples' rates (docs/timing.md).
//
// All in S (double, float, or the fixed-point type): the constants 1/T and ½
// are formed once by SetPeriod(); Predict() multiplies and adds only. For
// fixed point, ẍ = Δẋ·(1/T) must fit S's range (|Δẋ| ≤ 32 rad/s per period at
// 1 kHz in Q16.16). A sample that is not the next period (a State lost or
// skipped) keeps the previous ẍ. Allocation-free, no exceptions.
#pragma once

#include <cstdint>

#include "common/control/types.hpp"
#include "common/math/scalar_math.hpp"

namespace hil::control {

template <typename S>
class KinematicPredictor {
 public:
  /// Precomputes 1/T for the control period [s] (configuration time).
  void SetPeriod(double period_s) { inverse_period_ = math::FromDouble<S>(1.0 / period_s); }

  void Reset() { have_previous_ = false; }

  /// The measurement sampled at period `step`, predicted forward by
  /// latency_s [s] (≥ 0). Also remembers the sample for the next ẍ.
  [[nodiscard]] Measurement<S> Predict(uint32_t step, const Measurement<S>& m, S latency_s) {
    if (have_previous_ && step == previous_step_ + 1) {
      acceleration_ = (m.velocity_rad_s - previous_velocity_) * inverse_period_;
    } else if (!have_previous_) {
      acceleration_ = math::FromDouble<S>(0.0);
    }
    have_previous_ = true;
    previous_step_ = step;
    previous_velocity_ = m.velocity_rad_s;
    const S half = math::FromDouble<S>(0.5);
    const S velocity_gain = acceleration_ * latency_s;  // ẍ·L [rad/s]
    return Measurement<S>{m.position_rad + latency_s * (m.velocity_rad_s + half * velocity_gain),
                          m.velocity_rad_s + velocity_gain};
  }

  [[nodiscard]] S acceleration_rad_s2() const { return acceleration_; }

 private:
  S inverse_period_ = math::FromDouble<S>(1000.0);
  S previous_velocity_ = math::FromDouble<S>(0.0);
  S acceleration_ = math::FromDouble<S>(0.0);
  uint32_t previous_step_ = 0;
  bool have_previous_ = false;
};

}  // namespace hil::control
