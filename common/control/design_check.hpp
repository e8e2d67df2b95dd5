// Design checker for an SP-SD configuration on a scenario. It needs the true
// plant parameters, so it is a design-time tool (hil-sim, tests), never run
// inside the firmware. Reports:
//  - the ε bound of eq. (7), term by term;
//  - the input bound of the proof ("Bounded Input"): M_1 + M_2 + sup‖X‖·‖M_a‖
//    against T, and a tighter one, sup Σ_j |X_j|·M_aj (same argument without
//    Cauchy–Schwarz);
//  - whether each estimate bound M_aj covers θ*_j/δ_m (full compensation of
//    the worst loss of effectiveness, see paper-notes.md);
//  - the sampled-data view the paper does not take: the fastest pole of the
//    linearised error loop m s² + (f_v + K_2 σ'_2M) s + K_1 σ'_1M = 0, and the
//    phase lag it suffers from the zero-order hold and the command latency,
//    ω·(T_s/2 + L). Above kMaxPhaseLagRad the loop degrades or goes unstable
//    (calibrated on the sampled runs in paper-notes.md: Example 1 at 1 kHz is
//    0.27 rad, 47× worse; Example 2 at 1 kHz + 0.8 ms is 0.26 rad, saturating;
//    the good cases sit at or below 0.235 rad).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "common/control/spsd_controller.hpp"
#include "common/model/actuator_model.hpp"
#include "common/model/reference.hpp"

namespace hil::control {

struct DesignInputs {
  model::PlantParams plant;
  SpsdConfig<double> controller;
  model::ReferenceTrajectory<double> reference;
  double delta_min = 1.0;       // δ_m
  double duration_s = 10.0;     // horizon for sup over the trajectory
  double period_s = 1e-3;       // control period T_s
  double latency_s = 0.0;       // command latency L
};

struct DesignReport {
  std::array<double, 3> epsilon_terms{};  // the three terms of (7)
  double epsilon_max = 0.0;               // min of them
  double epsilon = 0.0;
  bool epsilon_ok = false;
  double c2 = 0.0;                        // C_2 of W_D2
  double sup_regressor_norm = 0.0;        // sup_t ‖X‖
  double estimate_bound_norm = 0.0;       // ‖[M_a1 … M_a4]‖
  double input_bound_Nm = 0.0;            // M_1 + M_2 + sup‖X‖·‖M_a‖
  double input_margin_Nm = 0.0;           // T − input_bound
  bool input_bound_ok = false;
  double input_bound_tight_Nm = 0.0;      // M_1 + M_2 + sup Σ|X_j| M_aj
  bool input_bound_tight_ok = false;
  std::array<bool, 4> estimate_covers{};  // M_aj > |θ*_j|/δ_m
  bool restoring_bounded = true;          // Assumption 1
  bool guaranteed = false;                // inside Proposition 1's conditions
  double loop_pole_rad_s = 0.0;           // fastest pole of the error loop
  double phase_lag_rad = 0.0;             // ω·(T_s/2 + L)
  bool sampling_ok = false;
  double max_period_s = 0.0;              // largest T_s with lag ≤ limit at this L
  double max_latency_s = 0.0;             // largest L with lag ≤ limit at this T_s
};

inline constexpr double kMaxPhaseLagRad = 0.25;

[[nodiscard]] inline DesignReport CheckDesign(const DesignInputs& in) {
  DesignReport r;
  const auto& c = in.controller;
  const auto& p = in.plant;
  const double m = p.inertia_kg_m2, fv = p.viscous_Nm_s_rad, fc = p.coulomb_Nm;
  const double dm = in.delta_min;
  const double s1 = c.sigma1.MaxSlope(), s2 = c.sigma2.MaxSlope();
  const double k1s = c.k1 * s1;
  const double tanh_slope = 1.0;  // σ'_TM: max slope of tanh
  r.c2 = c.k2 * s2 + fc * p.beta_s_rad * tanh_slope + fv + 1.0;
  r.epsilon_terms = {std::sqrt(m * dm / k1s), fv / (m * k1s),
                     4.0 * dm * fv / (4.0 * m * dm * k1s + r.c2 * r.c2)};
  r.epsilon_max = *std::min_element(r.epsilon_terms.begin(), r.epsilon_terms.end());
  r.epsilon = c.epsilon;
  r.epsilon_ok = c.epsilon <= r.epsilon_max;

  // sup over the trajectory of ‖X‖ and Σ|X_j| M_aj. g(x) depends on the
  // actual x, so its entry is bounded by sup|g| (Assumption 1).
  const double g_bound = p.g.Bound();
  r.restoring_bounded = g_bound >= 0.0;
  const double g_sup = r.restoring_bounded ? g_bound : 0.0;
  std::array<double, 4> ma{};
  for (int j = 0; j < 4; ++j) ma[j] = c.sigma_a[j].Bound();
  r.estimate_bound_norm = std::sqrt(ma[0] * ma[0] + ma[1] * ma[1] + ma[2] * ma[2] + ma[3] * ma[3]);
  const int samples = 20000;
  double sup_norm2 = 0.0, sup_weighted = 0.0;
  for (int i = 0; i <= samples; ++i) {
    const double t = in.duration_s * i / samples;
    const auto ref = in.reference.At(t);
    const double x1 = ref.acceleration_rad_s2, x2 = ref.velocity_rad_s;
    const double x3 = std::tanh(c.beta * ref.velocity_rad_s);
    sup_norm2 = std::max(sup_norm2, x1 * x1 + x2 * x2 + x3 * x3 + g_sup * g_sup);
    sup_weighted = std::max(sup_weighted, std::fabs(x1) * ma[0] + std::fabs(x2) * ma[1] +
                                              std::fabs(x3) * ma[2] + g_sup * ma[3]);
  }
  r.sup_regressor_norm = std::sqrt(sup_norm2);
  const double m12 = c.sigma1.Bound() + c.sigma2.Bound();
  r.input_bound_Nm = m12 + r.sup_regressor_norm * r.estimate_bound_norm;
  r.input_margin_Nm = p.torque_limit_Nm - r.input_bound_Nm;
  r.input_bound_ok = r.restoring_bounded && r.input_margin_Nm > 0.0;
  r.input_bound_tight_Nm = m12 + sup_weighted;
  r.input_bound_tight_ok = r.restoring_bounded && r.input_bound_tight_Nm < p.torque_limit_Nm;

  const std::array<double, 4> theta_star{m, fv, fc, p.alpha_Nm};
  for (int j = 0; j < 4; ++j) r.estimate_covers[j] = ma[j] > std::fabs(theta_star[j]) / dm;

  r.guaranteed = r.epsilon_ok && r.input_bound_ok && r.restoring_bounded;

  // Linearised error loop: m s² + c s + k = 0.
  const double damping = fv + c.k2 * s2;
  const double stiffness = k1s;
  const double disc = damping * damping - 4.0 * m * stiffness;
  r.loop_pole_rad_s =
      disc < 0.0 ? std::sqrt(stiffness / m) : (damping + std::sqrt(disc)) / (2.0 * m);
  r.phase_lag_rad = r.loop_pole_rad_s * (0.5 * in.period_s + in.latency_s);
  r.sampling_ok = r.phase_lag_rad <= kMaxPhaseLagRad;
  const double lag_budget_s = kMaxPhaseLagRad / r.loop_pole_rad_s;
  r.max_period_s = std::max(0.0, 2.0 * (lag_budget_s - in.latency_s));
  r.max_latency_s = std::max(0.0, lag_budget_s - 0.5 * in.period_s);
  return r;
}

}  // namespace hil::control
