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
//    with the sampled runs of Example 1; not calibrated for other loops.
// Host-only (hil-sim --check, the run's design report, hil-sweep): never in
// an MCU image. The checks are in design_check.cpp.
#pragma once

#include <array>
#include <cstdint>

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

/// Checks a controller's design on a scenario (docs/design_check.md): the
/// paper's Assumptions 1-4, the SP-SD ε bound (7), the input bounds of each
/// law and the sampled-data heuristic, with and without latency compensation.
[[nodiscard]] DesignReport CheckDesign(const DesignInputs& in);

}  // namespace hil::control
