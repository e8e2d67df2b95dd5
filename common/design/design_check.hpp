// Design checker for a controller on a scenario. It needs the true plant
// parameters, so it is a design-time tool (hil-sim, tests), never run inside
// the firmware. What it checks (docs/design_check.md):
//  - Assumptions 1–4 of the paper: α·g bounded, |θ*_j| below the estimate
//    bounds, Δ(t) piecewise constant in [δ_m, 1] with a dwell time, x_d C²
//    and bounded (its sup |x_d|, |ẋ_d|, |ẍ_d|);
//  - SP-SD: the ε bound of eq. (7), term by term; the input bound of the
//    proof ("Bounded Input") M_1 + M_2 + sup‖X‖·‖M_a‖ against T and a
//    tighter one, sup Σ_j |X_j|·M_aj; whether each M_aj covers θ*_j/δ_m;
//  - PD: |u| ≤ M_1 + M_2 + sup|X·θ_nominal|; Z00: |u| ≤ B + K_1 + K_2 (the
//    projection keeps φ̂ in [0, B], |tanh| ≤ 1);
//  - when g is unbounded (Assumption 1 fails), the X_4 = g(x) entry of those
//    bounds is taken over the range x can reach: eq. (1) driven by |τ| ≤ T
//    (which the actuator guarantees whatever the controller does) is a
//    damped linear oscillator plus a bounded Coulomb term, so
//    |x(t)| ≤ sqrt(x₀² + m ẋ₀²/α) + ‖h‖₁ (T + f_c), with h the impulse
//    response of 1/(m s² + f_v s + α): ‖h‖₁ = coth(π ζ / (2 sqrt(1 − ζ²)))/α
//    underdamped, 1/α otherwise (plant g(x) = x, α > 0, f_v > 0; else no
//    range and the bounds are infinite). A second, unguaranteed figure takes
//    |x − x_d| ≤ |x̄(0)| (the error never beyond its initial value);
//  - the sampled-data view the paper does not take (every controller): the
//    fastest pole ω of the linearised error loop m s² + c s + k and the
//    phase ω·(T_s + L) it loses over one sample's age at the end of its hold
//    (period + command latency). Above kMaxPhaseLagRad the loop degrades.
//    This is a heuristic fitted to the sweep of Example 2 SP-SD over
//    {500 … 2000} Hz × {0 … 1.2} ms (kSamplingCalibration) and consistent
//    with paper-notes.md's sampled runs of Example 1; not calibrated for
//    other loops.
// MCU-safe (no heap, no exceptions, no host headers), like all of control/.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "common/control/pd_controller.hpp"
#include "common/control/spsd_controller.hpp"
#include "common/control/types.hpp"
#include "common/control/z00_controller.hpp"
#include "common/model/actuator_model.hpp"
#include "common/model/fault_schedule.hpp"
#include "common/model/reference.hpp"

namespace hil::control {

struct DesignInputs {
  ControllerKind kind = ControllerKind::kSpsd;
  model::PlantParams plant;
  model::PlantState initial{0.0, 0.0};  // x(0), ẋ(0)
  SpsdConfig<double> controller;        // SP-SD
  PdConfig<double> pd{};                // PD (kind = kPd)
  Z00Config<double> z00{};              // Z00 (kind = kZ00)
  model::ReferenceTrajectory<double> reference;
  model::FaultSchedule schedule = model::FaultSchedule::Healthy();
  double delta_min = 1.0;       // δ_m
  double duration_s = 10.0;     // horizon for sup over the trajectory [s]
  double period_s = 1e-3;       // control period T_s [s]
  double latency_s = 0.0;       // command latency L [s]
  double compensation_latency_s = 0.0;  // L_c the law predicts over [s]; 0: no compensation
};

// Where the X_4 = g(x) entry of the input bounds was bounded.
enum class PositionRange : uint8_t {
  kAnyPosition = 0,  // g bounded (Assumption 1): sup |g| over all x
  kPlantReach = 1,   // g unbounded: over |x| ≤ the plant's reach under |τ| ≤ T
  kUnbounded = 2,    // g unbounded and the plant's reach is not bounded (α ≤ 0 or f_v ≤ 0)
};

struct DesignReport {
  ControllerKind kind = ControllerKind::kSpsd;
  double period_s = 0.0, latency_s = 0.0;  // as given [s]
  double torque_limit_Nm = 0.0;            // T
  model::RestoringShape g_shape = model::RestoringShape::kNone;  // the plant's g
  std::array<double, 4> theta_star{};      // [m, f_v, f_c, α] of the plant
  std::array<double, 4> estimate_bounds{}; // SP-SD: M_aj; PD: |θ_nominal,j|
  // Assumption 1: |α g(x)| ≤ B_RF.
  bool restoring_bounded = true;
  double restoring_bound_Nm = 0.0;         // B_RF = α sup|g| (∞ when unbounded)
  PositionRange position_range = PositionRange::kAnyPosition;
  double reach_rad = 0.0;                  // bound on |x| (kPlantReach), else ∞
  double g_sup = 0.0;                      // sup |g| used in the bounds
  double tracking_range_rad = 0.0;         // sup |x_d| + |x̄(0)|
  // Assumption 2: |θ*_j| < B_aj, B_aj the estimate bounds M_aj (SP-SD).
  std::array<bool, 4> theta_within_bounds{};
  bool assumption2_holds = false;
  // Assumption 3: Δ(t) piecewise constant in [δ_m, 1], dwell, jumps.
  model::ScheduleError schedule_error = model::ScheduleError::kOk;
  bool assumption3_holds = false;
  double delta_min = 1.0;
  double min_dwell_s = 0.0;
  // Assumption 4: x_d C² (sinusoid and minimum jerk are) and bounded.
  double sup_xd_rad = 0.0, sup_xd_dot_rad_s = 0.0, sup_xd_ddot_rad_s2 = 0.0;
  bool assumption4_holds = false;
  // ε bound (7) (SP-SD).
  std::array<double, 3> epsilon_terms{};  // the three terms of (7)
  double epsilon_max = 0.0;               // min of them
  double epsilon = 0.0;
  bool epsilon_ok = false;
  double c2 = 0.0;                        // C_2 of W_D2
  // Input bounds [N·m].
  double sup_regressor_norm = 0.0;        // sup_t ‖X‖ (g over the range above)
  double estimate_bound_norm = 0.0;       // ‖[M_a1 … M_a4]‖
  double m12_Nm = 0.0;                    // M_1 + M_2 (Z00: K_1 + K_2)
  double feedforward_sup_Nm = 0.0;        // PD: sup|X·θ_nominal|; Z00: B
  double input_bound_Nm = 0.0;            // SP-SD: M_1 + M_2 + sup‖X‖·‖M_a‖; PD, Z00: theirs
  double input_margin_Nm = 0.0;           // T − input_bound
  bool input_bound_ok = false;
  double input_bound_tight_Nm = 0.0;      // SP-SD: M_1 + M_2 + sup Σ|X_j| M_aj
  bool input_bound_tight_ok = false;
  double input_bound_tracking_Nm = 0.0;   // the proof's bound over the tracking range (g unbounded)
  std::array<bool, 4> estimate_covers{};  // M_aj > |θ*_j|/δ_m
  bool guaranteed = false;                // inside Proposition 1's conditions (SP-SD only)
  // Sampled data (every controller).
  double loop_pole_rad_s = 0.0;           // fastest pole of the error loop
  double phase_lag_rad = 0.0;             // ω·(T_s + L)
  bool sampling_ok = false;
  double max_period_s = 0.0;              // largest T_s with lag ≤ limit at this L
  double max_latency_s = 0.0;             // largest L with lag ≤ limit at this T_s
  // Latency compensation (control/latency_predictor.hpp): the prediction
  // removes L_c of the sample's age, so what is left is |L − L_c|.
  double compensation_latency_s = 0.0;    // L_c as given [s]
  bool compensation_needed = false;       // the uncompensated loop warns (!sampling_ok)
  double compensated_phase_lag_rad = 0.0; // ω·(T_s + |L − L_c|)
  bool compensation_enough = false;       // that is within the limit
};

inline constexpr double kMaxPhaseLagRad = 0.32;  // [rad]

// The measured points of the sampling heuristic: Example 2 SP-SD (60 s,
// hil-sim, double), rate × latency. degraded: the run saturated (|Δu| ≥ T in
// some period) or its RMS error after 5 s exceeded 3× the continuous-time
// 5.6e-3 rad. The heuristic's verdict at a point is
// kSamplingCalibrationPoleRadS·(1/rate + L) > kMaxPhaseLagRad; DesignText
// lists the points where verdict and outcome differ, and
// tests/design/sampling_calibration_test.cpp re-runs every point.
struct SamplingCalibrationPoint {
  double rate_hz;
  double latency_s;
  bool degraded;  // the simulated outcome
};

inline constexpr double kSamplingCalibrationPoleRadS = 196.2;  // Example 2 SP-SD's ω
inline constexpr std::array<SamplingCalibrationPoint, 42> kSamplingCalibration{{
    {500, 0.0e-3, true}, {500, 0.2e-3, true}, {500, 0.4e-3, true}, {500, 0.6e-3, true},
    {500, 0.8e-3, true}, {500, 1.0e-3, true}, {500, 1.2e-3, true}, {750, 0.0e-3, false},
    {750, 0.2e-3, false}, {750, 0.4e-3, true}, {750, 0.6e-3, true}, {750, 0.8e-3, true},
    {750, 1.0e-3, true}, {750, 1.2e-3, true}, {1000, 0.0e-3, false}, {1000, 0.2e-3, false},
    {1000, 0.4e-3, false}, {1000, 0.6e-3, false}, {1000, 0.8e-3, true}, {1000, 1.0e-3, true},
    {1000, 1.2e-3, true}, {1250, 0.0e-3, false}, {1250, 0.2e-3, false}, {1250, 0.4e-3, false},
    {1250, 0.6e-3, false}, {1250, 0.8e-3, false}, {1250, 1.0e-3, true}, {1250, 1.2e-3, true},
    {1500, 0.0e-3, false}, {1500, 0.2e-3, false}, {1500, 0.4e-3, false}, {1500, 0.6e-3, false},
    {1500, 0.8e-3, false}, {1500, 1.0e-3, true}, {1500, 1.2e-3, true}, {2000, 0.0e-3, false},
    {2000, 0.2e-3, false}, {2000, 0.4e-3, false}, {2000, 0.6e-3, false}, {2000, 0.8e-3, false},
    {2000, 1.0e-3, false}, {2000, 1.2e-3, true},
}};

[[nodiscard]] inline bool SamplingHeuristicWarns(double pole_rad_s, double period_s,
                                                 double latency_s) {
  return pole_rad_s * (period_s + latency_s) > kMaxPhaseLagRad;
}

namespace design_detail {

// ‖h‖₁ of 1/(m s² + f_v s + α) [rad/(N·m)]; ∞ when it is not finite.
[[nodiscard]] inline double ImpulseResponseL1(double m, double fv, double alpha) {
  if (!(alpha > 0.0) || !(fv > 0.0) || !(m > 0.0)) return std::numeric_limits<double>::infinity();
  const double zeta = fv / (2.0 * std::sqrt(m * alpha));
  if (zeta >= 1.0) return 1.0 / alpha;  // h ≥ 0: ‖h‖₁ = H(0)
  const double arg = 3.14159265358979323846 * zeta / (2.0 * std::sqrt(1.0 - zeta * zeta));
  return 1.0 / (alpha * std::tanh(arg));
}

// sup |g| over |x| ≤ r.
[[nodiscard]] inline double GSup(const model::RestoringForce<double>& g, double r) {
  const double b = g.Bound();
  return b >= 0.0 ? b : r;  // the only unbounded shape is g(x) = x
}

// Fastest pole of m s² + c s + k = 0 [rad/s].
[[nodiscard]] inline double FastestPole(double m, double c, double k) {
  const double disc = c * c - 4.0 * m * k;
  return disc < 0.0 ? std::sqrt(k / m) : (c + std::sqrt(disc)) / (2.0 * m);
}

}  // namespace design_detail

[[nodiscard]] inline DesignReport CheckDesign(const DesignInputs& in) {
  namespace dd = design_detail;
  DesignReport r;
  r.kind = in.kind;
  r.period_s = in.period_s;
  r.latency_s = in.latency_s;
  const auto& p = in.plant;
  const double m = p.inertia_kg_m2, fv = p.viscous_Nm_s_rad, fc = p.coulomb_Nm;
  r.torque_limit_Nm = p.torque_limit_Nm;
  r.g_shape = p.g.shape;
  r.theta_star = {m, fv, fc, p.alpha_Nm};
  const double dm = in.delta_min;
  const double inf = std::numeric_limits<double>::infinity();

  // Assumption 3.
  r.schedule_error = in.schedule.Validate();
  r.assumption3_holds = r.schedule_error == model::ScheduleError::kOk;
  r.delta_min = dm;
  r.min_dwell_s = in.schedule.min_dwell_s();

  // Assumption 4 and the initial error, sampled over the horizon.
  const int samples = 20000;
  for (int i = 0; i <= samples; ++i) {
    const auto ref = in.reference.At(in.duration_s * i / samples);
    r.sup_xd_rad = std::max(r.sup_xd_rad, std::fabs(ref.position_rad));
    r.sup_xd_dot_rad_s = std::max(r.sup_xd_dot_rad_s, std::fabs(ref.velocity_rad_s));
    r.sup_xd_ddot_rad_s2 = std::max(r.sup_xd_ddot_rad_s2, std::fabs(ref.acceleration_rad_s2));
  }
  r.assumption4_holds = std::isfinite(r.sup_xd_rad) && std::isfinite(r.sup_xd_dot_rad_s) &&
                        std::isfinite(r.sup_xd_ddot_rad_s2);
  const double initial_error = std::fabs(in.initial.position_rad - in.reference.At(0.0).position_rad);
  r.tracking_range_rad = r.sup_xd_rad + initial_error;

  // Assumption 1, and the range over which g enters the bounds.
  const model::RestoringForce<double>& g_ctrl =
      in.kind == ControllerKind::kPd ? in.pd.g : in.controller.g;
  r.restoring_bounded = p.g.Bound() >= 0.0 || p.alpha_Nm == 0.0;
  r.restoring_bound_Nm = r.restoring_bounded ? std::fabs(p.alpha_Nm) * std::max(0.0, p.g.Bound()) : inf;
  if (g_ctrl.Bound() >= 0.0) {
    r.position_range = PositionRange::kAnyPosition;
    r.reach_rad = inf;
  } else {
    const double x0 = in.initial.position_rad, v0 = in.initial.velocity_rad_s;
    // The oscillator argument needs the plant's own restoring force to be α·x.
    const bool spring = p.g.shape == model::RestoringShape::kLinear && p.alpha_Nm > 0.0;
    const double free = spring ? std::sqrt(x0 * x0 + m * v0 * v0 / p.alpha_Nm) : inf;
    r.reach_rad = free + dd::ImpulseResponseL1(m, fv, p.alpha_Nm) * (p.torque_limit_Nm + fc);
    r.position_range = std::isfinite(r.reach_rad) ? PositionRange::kPlantReach
                                                  : PositionRange::kUnbounded;
  }
  r.g_sup = dd::GSup(g_ctrl, r.reach_rad);
  const double g_track = dd::GSup(g_ctrl, r.tracking_range_rad);

  const double torque_limit = p.torque_limit_Nm;
  double damping = 0.0, stiffness = 0.0;
  if (in.kind == ControllerKind::kZ00) {
    const auto& z = in.z00;
    // τ = Y φ̂ − K_1 tanh(x̄) − K_2 tanh(ẋ): |Y| ≤ 1, φ̂ ∈ [0, B] by the projection.
    r.m12_Nm = z.k1 + z.k2;
    r.feedforward_sup_Nm = std::fabs(z.phi_max);
    r.input_bound_Nm = r.feedforward_sup_Nm + r.m12_Nm;
    r.input_bound_tight_Nm = r.input_bound_tracking_Nm = r.input_bound_Nm;
    damping = fv + z.k2;  // tanh slope 1, on ẋ = ẋ̄ + ẋ_d
    stiffness = z.k1;
  } else {
    const bool pd = in.kind == ControllerKind::kPd;
    const Saturation<double>& s1 = pd ? in.pd.sigma1 : in.controller.sigma1;
    const Saturation<double>& s2 = pd ? in.pd.sigma2 : in.controller.sigma2;
    const double k1 = pd ? in.pd.k1 : in.controller.k1, k2 = pd ? in.pd.k2 : in.controller.k2;
    const double beta = pd ? in.pd.beta : in.controller.beta;
    damping = fv + k2 * s2.MaxSlope();
    stiffness = k1 * s1.MaxSlope();
    const double m12 = s1.Bound() + s2.Bound();
    r.m12_Nm = m12;
    // Weights of |X_j|: SP-SD the estimate bounds M_aj, PD |θ_nominal,j|.
    std::array<double, 4> w{};
    for (int j = 0; j < 4; ++j) {
      w[j] = pd ? std::fabs(in.pd.theta_nominal(j)) : in.controller.sigma_a[j].Bound();
    }
    r.estimate_bounds = w;
    r.estimate_bound_norm = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2] + w[3] * w[3]);
    double sup_norm2 = 0.0, sup_weighted = 0.0, sup_norm2_track = 0.0, sup_weighted_track = 0.0;
    for (int i = 0; i <= samples; ++i) {
      const auto ref = in.reference.At(in.duration_s * i / samples);
      const double x1 = ref.acceleration_rad_s2, x2 = ref.velocity_rad_s;
      const double x3 = std::tanh(beta * ref.velocity_rad_s);
      const double n3 = x1 * x1 + x2 * x2 + x3 * x3;
      sup_norm2 = std::max(sup_norm2, n3 + r.g_sup * r.g_sup);
      sup_norm2_track = std::max(sup_norm2_track, n3 + g_track * g_track);
      // PD: |X·θ| ≤ |X_1..3·θ_1..3| + |θ_4| sup|g|; SP-SD: Σ|X_j| M_aj.
      const double head = pd ? std::fabs(x1 * in.pd.theta_nominal(0) +
                                          x2 * in.pd.theta_nominal(1) + x3 * in.pd.theta_nominal(2))
                             : std::fabs(x1) * w[0] + std::fabs(x2) * w[1] + std::fabs(x3) * w[2];
      sup_weighted = std::max(sup_weighted, head + r.g_sup * w[3]);
      sup_weighted_track = std::max(sup_weighted_track, head + g_track * w[3]);
    }
    r.sup_regressor_norm = std::sqrt(sup_norm2);
    r.feedforward_sup_Nm = sup_weighted;
    r.input_bound_tight_Nm = m12 + sup_weighted;
    r.input_bound_Nm = pd ? r.input_bound_tight_Nm : m12 + r.sup_regressor_norm * r.estimate_bound_norm;
    r.input_bound_tracking_Nm =
        pd ? m12 + sup_weighted_track : m12 + std::sqrt(sup_norm2_track) * r.estimate_bound_norm;
  }
  r.input_margin_Nm = torque_limit - r.input_bound_Nm;
  r.input_bound_ok = std::isfinite(r.input_bound_Nm) && r.input_margin_Nm > 0.0;
  r.input_bound_tight_ok =
      std::isfinite(r.input_bound_tight_Nm) && r.input_bound_tight_Nm < torque_limit;

  if (in.kind == ControllerKind::kSpsd) {
    const auto& c = in.controller;
    const double k1s = c.k1 * c.sigma1.MaxSlope();
    const double tanh_slope = 1.0;  // σ'_TM: max slope of tanh
    r.c2 = c.k2 * c.sigma2.MaxSlope() + fc * p.beta_s_rad * tanh_slope + fv + 1.0;
    r.epsilon_terms = {std::sqrt(m * dm / k1s), fv / (m * k1s),
                       4.0 * dm * fv / (4.0 * m * dm * k1s + r.c2 * r.c2)};
    r.epsilon_max = *std::min_element(r.epsilon_terms.begin(), r.epsilon_terms.end());
    r.epsilon = c.epsilon;
    r.epsilon_ok = c.epsilon <= r.epsilon_max;
    const std::array<double, 4>& theta_star = r.theta_star;
    r.assumption2_holds = true;
    for (int j = 0; j < 4; ++j) {
      const double maj = c.sigma_a[j].Bound();
      r.theta_within_bounds[j] = std::fabs(theta_star[j]) < maj || theta_star[j] == 0.0;
      r.assumption2_holds = r.assumption2_holds && r.theta_within_bounds[j];
      r.estimate_covers[j] = maj > std::fabs(theta_star[j]) / dm;
    }
    r.guaranteed = r.restoring_bounded && r.assumption2_holds && r.assumption3_holds &&
                   r.assumption4_holds && r.epsilon_ok && r.input_bound_ok;
  }

  // Linearised error loop m s² + c s + k = 0 and the phase lost over T_s + L.
  r.loop_pole_rad_s = dd::FastestPole(m, damping, stiffness);
  r.phase_lag_rad = r.loop_pole_rad_s * (in.period_s + in.latency_s);
  r.sampling_ok = !SamplingHeuristicWarns(r.loop_pole_rad_s, in.period_s, in.latency_s);
  const double lag_budget_s = kMaxPhaseLagRad / r.loop_pole_rad_s;
  r.max_period_s = std::max(0.0, lag_budget_s - in.latency_s);
  r.max_latency_s = std::max(0.0, lag_budget_s - in.period_s);
  // With compensation (hil-sim sweeps, docs/timing.md: Example 2 at 1 kHz,
  // L_c = L holds RMS 5.71e-3 up to 4 ms; L_c = 0.7 ms fixed holds for L in
  // 0–1.3 ms and saturates at 1.5 ms): the residual age |L − L_c| counts.
  r.compensation_latency_s = in.compensation_latency_s;
  r.compensation_needed = !r.sampling_ok;
  r.compensated_phase_lag_rad =
      r.loop_pole_rad_s * (in.period_s + std::fabs(in.latency_s - in.compensation_latency_s));
  r.compensation_enough = !(r.compensated_phase_lag_rad > kMaxPhaseLagRad);
  return r;
}

}  // namespace hil::control
