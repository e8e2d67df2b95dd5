// The actuator/plant of eq. (1) with the actuator output of eq. (3):
//
//   m ẍ + f_v ẋ + f_c tanh(β ẋ) + α g(x) = τ,    τ = T·sat(Δ·u / T)
//
// integrated with fixed-step classical RK4. The plant emulator (hil_plant/)
// holds u over each control period (zero-order hold) and splits the period at
// Δ switch times and command arrival times, so within one integration segment
// τ is constant. Double precision: this is the ground truth, host-side.
#pragma once

#include <cmath>

#include "common/model/restoring_force.hpp"

namespace hil::model {

struct PlantParams {
  double inertia_kg_m2;          // m > 0
  double viscous_Nm_s_rad;       // f_v > 0
  double coulomb_Nm;             // f_c ≥ 0
  double beta_s_rad;             // β of tanh(β ẋ)
  double alpha_Nm;               // α ≥ 0: restoring force magnitude
  RestoringForce<double> g;      // shape of g(x)
  double torque_limit_Nm;        // T > 0

  // [plant] (its physically meaningful ranges: beyond them the emulator's
  // numbers mean nothing, or turn to NaN).
  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Range;
    using fields::Required;
    v(Required("inertia_kg_m2", "kg·m²", Range::Closed(1e-7, 1e3), "m"), s.inertia_kg_m2...);
    v(Required("viscous_Nm_s_rad", "N·m·s/rad", Range::AboveUpTo(0.0, 1e4), "f_v"),
      s.viscous_Nm_s_rad...);
    v(Required("coulomb_Nm", "N·m", Range::Closed(0.0, 1e4), "f_c"), s.coulomb_Nm...);
    v(Required("beta_s_rad", "s/rad", Range::Closed(0.0, 1e6), "β of tanh(β ẋ)"), s.beta_s_rad...);
    v(fields::Optional("alpha_Nm", "N·m", Range::Closed(0.0, 1e4), "α: restoring force magnitude"),
      s.alpha_Nm...);
    v(fields::Optional("g", "", Range::Any(), "shape of g(x)").Inline(), s.g...);
    v(Required("torque_limit_Nm", "N·m", Range::AboveUpTo(0.0, 1e5), "T: actuator limit"),
      s.torque_limit_Nm...);
  }
};

struct PlantState {
  double position_rad;
  double velocity_rad_s;
};

// sat(s) = sign(s)·min(|s|, 1), eq. (3).
[[nodiscard]] inline double Sat(double s) { return s > 1.0 ? 1.0 : (s < -1.0 ? -1.0 : s); }

// τ = T·sat(Δ u / T) [N·m].
[[nodiscard]] inline double ActuatorOutput(double delta, double u_Nm, double limit_Nm) {
  return limit_Nm * Sat(delta * u_Nm / limit_Nm);
}

// |Δ u| ≥ T: the actuator is at its limit.
[[nodiscard]] inline bool IsSaturated(double delta, double u_Nm, double limit_Nm) {
  return std::fabs(delta * u_Nm) >= limit_Nm;
}

// ẍ from eq. (1) [rad/s²].
[[nodiscard]] inline double Acceleration(const PlantParams& p, const PlantState& s,
                                         double tau_Nm) {
  const double friction = p.viscous_Nm_s_rad * s.velocity_rad_s +
                          p.coulomb_Nm * std::tanh(p.beta_s_rad * s.velocity_rad_s);
  return (tau_Nm - friction - p.alpha_Nm * p.g(s.position_rad)) / p.inertia_kg_m2;
}

// One classical RK4 step of size h [s] with τ held constant.
[[nodiscard]] inline PlantState Rk4Step(const PlantParams& p, const PlantState& s, double tau_Nm,
                                        double h_s) {
  auto f = [&](const PlantState& y) {
    return PlantState{y.velocity_rad_s, Acceleration(p, y, tau_Nm)};
  };
  auto add = [](const PlantState& y, const PlantState& d, double k) {
    return PlantState{y.position_rad + k * d.position_rad, y.velocity_rad_s + k * d.velocity_rad_s};
  };
  const PlantState k1 = f(s);
  const PlantState k2 = f(add(s, k1, 0.5 * h_s));
  const PlantState k3 = f(add(s, k2, 0.5 * h_s));
  const PlantState k4 = f(add(s, k3, h_s));
  return PlantState{
      s.position_rad + h_s / 6.0 *
                           (k1.position_rad + 2.0 * k2.position_rad + 2.0 * k3.position_rad +
                            k4.position_rad),
      s.velocity_rad_s + h_s / 6.0 *
                             (k1.velocity_rad_s + 2.0 * k2.velocity_rad_s +
                              2.0 * k3.velocity_rad_s + k4.velocity_rad_s)};
}

// Integrates over a segment of length `duration_s` with τ constant, in equal
// RK4 steps no longer than `max_step_s`.
[[nodiscard]] inline PlantState IntegrateSegment(const PlantParams& p, PlantState s,
                                                 double tau_Nm, double duration_s,
                                                 double max_step_s) {
  if (!(duration_s > 0.0)) return s;
  const int n = static_cast<int>(std::ceil(duration_s / max_step_s - 1e-9));
  const int steps = n < 1 ? 1 : n;
  const double h = duration_s / steps;
  for (int i = 0; i < steps; ++i) s = Rk4Step(p, s, tau_Nm, h);
  return s;
}

}  // namespace hil::model
