// The design report of a scenario: the checker's inputs from the scenario,
// the report as JSON (hil-sim --check --json, metrics.json) and as text
// (hil-sim --check and its summary).
#include "hil_plant/run/design_report.hpp"

#include <array>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace hil::plant {

control::DesignInputs DesignInputsFor(const config::Scenario& s, double control_rate_hz,
                                      double latency_s) {
  control::DesignInputs in;
  in.kind = s.controller.kind;
  in.plant = s.plant.params;
  in.initial = s.plant.initial;
  in.controller = s.controller.spsd;
  in.pd = s.controller.pd;
  in.z00 = s.controller.z00;
  in.reference = s.controller.reference;
  in.schedule = s.plant.schedule;
  in.delta_min = s.plant.schedule.delta_min();
  in.duration_s = s.controller.run.duration_s;
  in.period_s = 1.0 / control_rate_hz;
  in.latency_s = latency_s;
  if (s.controller.compensation != control::LatencyCompensation::kOff) {
    in.compensation_latency_s = s.controller.compensation_latency_s;
  }
  return in;
}

namespace {

const char* ToString(control::PositionRange r) {
  switch (r) {
    case control::PositionRange::kAnyPosition: return "any_position";
    case control::PositionRange::kPlantReach: return "plant_reach";
    case control::PositionRange::kUnbounded: return "unbounded";
  }
  return "?";
}

host::Json Array4(const std::array<double, 4>& a) {
  return {host::NumberOrNull(a[0]), host::NumberOrNull(a[1]), host::NumberOrNull(a[2]),
          host::NumberOrNull(a[3])};
}

host::Json Bools4(const std::array<bool, 4>& a) { return {a[0], a[1], a[2], a[3]}; }

// The calibration points where the sampling heuristic's verdict differs
// from the simulated outcome.
std::vector<control::SamplingCalibrationPoint> SamplingMisses() {
  std::vector<control::SamplingCalibrationPoint> out;
  for (const auto& c : control::kSamplingCalibration) {
    const bool warned = control::SamplingHeuristicWarns(control::kSamplingCalibrationPoleRadS,
                                                        1.0 / c.rate_hz, c.latency_s);
    if (warned != c.degraded) out.push_back(c);
  }
  return out;
}

}  // namespace

host::Json DesignJson(const control::DesignReport& r) {
  using host::NumberOrNull;
  host::Json j;
  j["controller"] = control::ToString(r.kind);
  j["period_s"] = NumberOrNull(r.period_s);
  j["latency_s"] = NumberOrNull(r.latency_s);
  j["T_Nm"] = NumberOrNull(r.torque_limit_Nm);
  j["assumption1_restoring_bounded"] = r.restoring_bounded;
  j["g_shape"] = model::ToString(r.g_shape);
  j["position_range"] = ToString(r.position_range);
  j["position_reach_rad"] = NumberOrNull(r.reach_rad);
  j["g_sup"] = NumberOrNull(r.g_sup);
  j["restoring_bound_Nm"] = NumberOrNull(r.restoring_bound_Nm);
  j["tracking_range_rad"] = NumberOrNull(r.tracking_range_rad);
  j["theta_star"] = Array4(r.theta_star);
  j["assumption3_fault_schedule_ok"] = r.assumption3_holds;
  j["assumption3_error"] = model::ToString(r.schedule_error);
  j["delta_min"] = NumberOrNull(r.delta_min);
  j["min_dwell_s"] = NumberOrNull(r.min_dwell_s);
  j["assumption4_reference_bounded"] = r.assumption4_holds;
  j["sup_abs_xd_rad"] = NumberOrNull(r.sup_xd_rad);
  j["sup_abs_xd_dot_rad_s"] = NumberOrNull(r.sup_xd_dot_rad_s);
  j["sup_abs_xd_ddot_rad_s2"] = NumberOrNull(r.sup_xd_ddot_rad_s2);
  j["m12_Nm"] = NumberOrNull(r.m12_Nm);
  j["input_bound_Nm"] = NumberOrNull(r.input_bound_Nm);
  j["input_margin_Nm"] = NumberOrNull(r.input_margin_Nm);
  j["input_bound_within_T"] = r.input_bound_ok;
  j["input_bound_tight_Nm"] = NumberOrNull(r.input_bound_tight_Nm);
  j["input_bound_tight_within_T"] = r.input_bound_tight_ok;
  j["input_bound_tracking_range_Nm"] = NumberOrNull(r.input_bound_tracking_Nm);
  if (r.kind == control::ControllerKind::kSpsd) {
    j["assumption2_theta_within_bounds"] = Bools4(r.theta_within_bounds);
    j["assumption2_holds"] = r.assumption2_holds;
    j["estimate_bounds"] = Array4(r.estimate_bounds);
    j["epsilon_bound_terms"] = {NumberOrNull(r.epsilon_terms[0]),
                                NumberOrNull(r.epsilon_terms[1]),
                                NumberOrNull(r.epsilon_terms[2])};
    j["epsilon_bound"] = NumberOrNull(r.epsilon_max);
    j["epsilon"] = NumberOrNull(r.epsilon);
    j["epsilon_within_bound"] = r.epsilon_ok;
    j["sup_regressor_norm"] = NumberOrNull(r.sup_regressor_norm);
    j["estimate_bound_norm"] = NumberOrNull(r.estimate_bound_norm);
    j["estimate_bounds_cover_theta_over_delta_min"] = Bools4(r.estimate_covers);
  } else {
    j["feedforward_sup_Nm"] = NumberOrNull(r.feedforward_sup_Nm);
  }
  j["restoring_force_bounded"] = r.restoring_bounded;
  j["guaranteed"] = r.guaranteed;
  j["loop_pole_rad_s"] = NumberOrNull(r.loop_pole_rad_s);
  j["phase_lag_rad"] = NumberOrNull(r.phase_lag_rad);
  j["phase_lag_limit_rad"] = control::kMaxPhaseLagRad;
  j["sampling_ok"] = r.sampling_ok;
  j["sampling_check_is_heuristic"] = true;
  j["sampling_calibration_points"] = control::kSamplingCalibration.size();
  host::Json misses = host::Json::array();
  for (const auto& c : SamplingMisses()) {
    misses.push_back({{"rate_hz", c.rate_hz}, {"latency_s", c.latency_s}, {"degraded", c.degraded}});
  }
  j["sampling_calibration_misses"] = misses;
  j["max_period_s"] = NumberOrNull(r.max_period_s);
  j["max_latency_s"] = NumberOrNull(r.max_latency_s);
  j["compensation_latency_s"] = r.compensation_latency_s;
  j["compensation_needed"] = r.compensation_needed;
  j["compensated_phase_lag_rad"] = NumberOrNull(r.compensated_phase_lag_rad);
  j["compensation_enough"] = r.compensation_enough;
  return j;
}

namespace {

const char* YesNo(bool b) { return b ? "yes" : "no"; }

const char* Formula(model::RestoringShape g) {
  switch (g) {
    case model::RestoringShape::kNone: return "0";
    case model::RestoringShape::kLinear: return "x";
    case model::RestoringShape::kSine: return "sin(x)";
    case model::RestoringShape::kSaturating: return "tanh(x/x_scale)";
  }
  return "?";
}

// The range over which g(x) enters the input bounds, and what Assumption 1's
// failure does to the guarantee.
void AppendAssumption1(std::ostringstream& o, const control::DesignReport& r, char* b,
                       std::size_t n) {
  const char* g = Formula(r.g_shape);
  if (r.restoring_bounded) {
    std::snprintf(b, n,
                  "design: Assumption 1 (|alpha*g(x)| <= B_RF): holds (g(x) = %s, alpha = %.4g N*m, "
                  "B_RF = %.4g N*m)\n",
                  g, r.theta_star[3], r.restoring_bound_Nm);
    o << b;
    return;
  }
  std::snprintf(b, n,
                "design: Assumption 1 (|alpha*g(x)| <= B_RF) FAILS: g(x) = %s is unbounded "
                "(alpha = %.4g N*m). The input bound of the proof needs sup|g|, so Proposition 1 "
                "does not apply as stated and no guarantee below is the paper's.\n",
                g, r.theta_star[3]);
  o << b;
  if (r.position_range == control::PositionRange::kPlantReach) {
    std::snprintf(b, n,
                  "design:   g is bounded over the range x can reach: eq. (1) driven by |tau| <= T "
                  "= %.4g N*m from x(0) gives |x| <= %.4g rad whatever the controller does, so "
                  "|g| <= %.4g rad in the input bounds below\n",
                  r.torque_limit_Nm, r.reach_rad, r.g_sup);
  } else {
    std::snprintf(b, n,
                  "design:   the plant's reach is not bounded (alpha <= 0 or f_v <= 0): the input "
                  "bounds below are infinite\n");
  }
  o << b;
  std::snprintf(b, n,
                "design:   if the error never exceeds its initial value, |x| <= sup|x_d| + "
                "|xbar(0)| = %.4g rad and the input bound would be %.4g N*m (not guaranteed)\n",
                r.tracking_range_rad, r.input_bound_tracking_Nm);
  o << b;
}

void AppendAssumptions2To4(std::ostringstream& o, const control::DesignReport& r, char* b,
                           std::size_t n) {
  if (r.kind == control::ControllerKind::kSpsd) {
    const auto& t = r.theta_star;
    const auto& m = r.estimate_bounds;
    std::snprintf(b, n,
                  "design: Assumption 2 (|theta*_j| < B_aj, B_aj = M_aj): %s: theta* = [%.4g "
                  "kg*m^2, %.4g N*m*s/rad, %.4g N*m, %.4g N*m], M_a = [%.4g %.4g %.4g %.4g]%s\n",
                  r.assumption2_holds ? "holds" : "FAILS", t[0], t[1], t[2], t[3], m[0], m[1],
                  m[2], m[3],
                  r.assumption2_holds ? ""
                                      : " (an estimate cannot reach theta*: outside Proposition 1)");
    o << b;
  }
  if (r.assumption3_holds) {
    std::snprintf(b, n,
                  "design: Assumption 3 (Delta piecewise constant in [delta_min, 1], dwell, "
                  "jumps): holds (delta_min = %.3g, min dwell %.4g s)\n",
                  r.delta_min, r.min_dwell_s);
  } else {
    std::snprintf(b, n,
                  "design: Assumption 3 (Delta piecewise constant in [delta_min, 1], dwell, "
                  "jumps) FAILS: %s (outside Proposition 1)\n",
                  model::ToString(r.schedule_error));
  }
  o << b;
  std::snprintf(b, n,
                "design: Assumption 4 (x_d C^2 and bounded): %s: sup|x_d| = %.4g rad, "
                "sup|x_d'| = %.4g rad/s, sup|x_d''| = %.4g rad/s^2\n",
                r.assumption4_holds ? "holds" : "FAILS", r.sup_xd_rad, r.sup_xd_dot_rad_s,
                r.sup_xd_ddot_rad_s2);
  o << b;
}

void AppendSpsd(std::ostringstream& o, const control::DesignReport& r, char* b, std::size_t n) {
  std::snprintf(b, n,
                "design: epsilon bound (7): epsilon = %.4g, bound = %.4g (terms %.4g, %.4g, "
                "%.4g): %s\n",
                r.epsilon, r.epsilon_max, r.epsilon_terms[0], r.epsilon_terms[1],
                r.epsilon_terms[2],
                r.epsilon_ok ? "within"
                             : "EXCEEDS the bound (outside Proposition 1: the Lyapunov decrease "
                               "of the proof is not shown)");
  o << b;
  std::snprintf(b, n,
                "design: input bound M1+M2+sup|X|*|Ma| = %.4g N*m against T = %.4g N*m, margin "
                "%.4g N*m: %s; tighter bound M1+M2+sup sum|X_j|*M_aj = %.4g N*m: %s\n",
                r.input_bound_Nm, r.torque_limit_Nm, r.input_margin_Nm,
                r.input_bound_ok ? "guaranteed below T"
                                 : "NOT guaranteed below T (the actuator may saturate)",
                r.input_bound_tight_Nm, r.input_bound_tight_ok ? "below T" : "not below T");
  o << b;
  const auto& c = r.estimate_covers;
  std::snprintf(b, n,
                "design: estimate bounds cover theta*/delta_min (full compensation of the worst "
                "Delta): [%s %s %s %s]\n",
                YesNo(c[0]), YesNo(c[1]), YesNo(c[2]), YesNo(c[3]));
  o << b;
}

void AppendBaseline(std::ostringstream& o, const control::DesignReport& r, char* b,
                    std::size_t n) {
  const bool z00 = r.kind == control::ControllerKind::kZ00;
  if (z00) {
    std::snprintf(b, n,
                  "design: actuator bound (Z00, eq. (15)): |u| <= B + (K1 + K2) = %.4g + %.4g = "
                  "%.4g N*m (projection keeps phi in [0, B], |tanh| <= 1) against T = %.4g N*m: "
                  "%s\n",
                  r.feedforward_sup_Nm, r.m12_Nm, r.input_bound_Nm, r.torque_limit_Nm,
                  r.input_bound_ok ? "below T" : "NOT below T (it may saturate)");
  } else {
    std::snprintf(b, n,
                  "design: actuator bound (PD + feedforward): |u| <= M1 + M2 + sup|X*theta_nominal| "
                  "= %.4g + %.4g = %.4g N*m against T = %.4g N*m: %s\n",
                  r.m12_Nm, r.feedforward_sup_Nm, r.input_bound_Nm, r.torque_limit_Nm,
                  r.input_bound_ok ? "below T" : "NOT below T (it may saturate)");
  }
  o << b;
  o << (z00 ? "design: guarantees that do not apply to z00: Proposition 1, its epsilon bound (7) "
              "and input bound, and Assumption 2 are about SP-SD; ref. [12]'s result is "
              "semi-global (the region of attraction depends on the gains) and does not model "
              "the loss of effectiveness Delta; its regressor has no restoring term, so alpha*g "
              "is left to the PD part\n"
            : "design: guarantees that do not apply to pd: none of Proposition 1 (no adaptation: "
              "the epsilon bound (7), the estimate bounds and Assumption 2 are about SP-SD); "
              "with Delta < 1 or a wrong theta_nominal the feedforward is off and the error is "
              "not guaranteed to vanish\n");
}

void AppendSampling(std::ostringstream& o, const control::DesignReport& r, char* b,
                    std::size_t n) {
  std::snprintf(b, n,
                "design: sampling at %.0f Hz, latency %.3g ms: loop pole %.4g rad/s, phase "
                "w*(Ts+L) = %.3g rad (limit %.2g rad): %s (max period %.3g ms at this latency, "
                "max latency %.3g ms at this rate)\n",
                1.0 / r.period_s, r.latency_s * 1e3, r.loop_pole_rad_s, r.phase_lag_rad,
                control::kMaxPhaseLagRad,
                r.sampling_ok ? "ok" : "WARNING: rate/latency outside the loop's range",
                r.max_period_s * 1e3, r.max_latency_s * 1e3);
  o << b;
  if (r.compensation_latency_s > 0.0 || r.compensation_needed) {
    std::snprintf(b, n,
                  "design: latency compensation %s: %s; with L_c = %.3g ms the residual age "
                  "|L - L_c| gives w*(Ts+|L-L_c|) = %.3g rad: %s\n",
                  r.compensation_latency_s > 0.0 ? "on" : "off",
                  r.compensation_needed ? "needed at this latency" : "not needed at this latency",
                  r.compensation_latency_s * 1e3, r.compensated_phase_lag_rad,
                  r.compensation_latency_s > 0.0
                      ? (r.compensation_enough ? "enough" : "NOT enough")
                      : (r.compensation_enough ? "ok" : "compensate ([controller] "
                                                        "latency_compensation)"));
    o << b;
  }
  const auto misses = SamplingMisses();
  std::snprintf(b, n,
                "design:   the sampling check is a heuristic (the paper is continuous-time): "
                "fitted on %zu hil-sim runs of Example 2 SP-SD (500-2000 Hz x 0-1.2 ms, "
                "docs/design_check.md), wrong at %zu of them%s",
                control::kSamplingCalibration.size(), misses.size(), misses.empty() ? "" : ":");
  o << b;
  for (const auto& c : misses) {
    std::snprintf(b, n, " %.4g Hz + %.3g ms (%s)", c.rate_hz, c.latency_s * 1e3,
                  c.degraded ? "degraded, not warned" : "warned, ran fine");
    o << b;
  }
  o << (r.kind == control::ControllerKind::kSpsd ? "" : "; not calibrated for this controller")
    << "\n";
}

}  // namespace

std::string DesignText(const control::DesignReport& r) {
  char b[1024];
  std::ostringstream o;
  o << "design: controller " << control::ToString(r.kind)
    << (r.kind == control::ControllerKind::kSpsd
            ? " (SP-SD, eqs. (4)-(6): Proposition 1's conditions checked)\n"
            : " (baseline: the sampling check and its actuator bound only)\n");
  AppendAssumption1(o, r, b, sizeof b);
  AppendAssumptions2To4(o, r, b, sizeof b);
  if (r.kind == control::ControllerKind::kSpsd) {
    AppendSpsd(o, r, b, sizeof b);
  } else {
    AppendBaseline(o, r, b, sizeof b);
  }
  AppendSampling(o, r, b, sizeof b);
  if (r.kind == control::ControllerKind::kSpsd) {
    o << "design: inside the paper's guarantees (Assumptions 1-4, epsilon bound (7), input "
         "bound below T): "
      << (r.guaranteed ? "yes" : "no") << "\n";
  }
  return o.str();
}

}  // namespace hil::plant
