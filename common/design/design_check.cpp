// The design checks of design_check.hpp, one function per part of the report.
#include "common/design/design_check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace hil::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kTrajectorySamples = 20000;  // points of the horizon the sups are taken over

// ‖h‖₁ of 1/(m s² + f_v s + α) [rad/(N·m)]; ∞ when it is not finite.
double ImpulseResponseL1(double m, double fv, double alpha) {
  if (!(alpha > 0.0) || !(fv > 0.0) || !(m > 0.0)) return kInf;
  const double zeta = fv / (2.0 * std::sqrt(m * alpha));
  if (zeta >= 1.0) return 1.0 / alpha;  // h ≥ 0: ‖h‖₁ = H(0)
  const double arg = 3.14159265358979323846 * zeta / (2.0 * std::sqrt(1.0 - zeta * zeta));
  return 1.0 / (alpha * std::tanh(arg));
}

// sup |g| over |x| ≤ r.
double GSup(const model::RestoringForce<double>& g, double r) {
  const double b = g.Bound();
  return b >= 0.0 ? b : r;  // the only unbounded shape is g(x) = x
}

// Fastest pole of m s² + c s + k = 0 [rad/s].
double FastestPole(double m, double c, double k) {
  const double disc = c * c - 4.0 * m * k;
  return disc < 0.0 ? std::sqrt(k / m) : (c + std::sqrt(disc)) / (2.0 * m);
}

// The reference at sample i of the horizon.
model::ReferenceSample<double> ReferenceAt(const DesignInputs& in, int i) {
  return in.reference.At(in.duration_s * i / kTrajectorySamples);
}

// The linearised error loop m s² + c s + k the law closes [N·m·s/rad, N·m/rad].
struct ErrorLoop {
  double damping = 0.0;
  double stiffness = 0.0;
};

// What the input bounds see of g: sup |g| over the plant's reach (r.g_sup)
// and over the tracking range.
struct RestoringSups {
  double reach = 0.0;
  double tracking = 0.0;
};

// The plant's own figures as given.
void CopyPlant(const DesignInputs& in, DesignReport& r) {
  const auto& p = in.plant;
  r.kind = in.kind;
  r.period_s = in.period_s;
  r.latency_s = in.latency_s;
  r.torque_limit_Nm = p.torque_limit_Nm;
  r.g_shape = p.g.shape;
  r.theta_star = {p.inertia_kg_m2, p.viscous_Nm_s_rad, p.coulomb_Nm, p.alpha_Nm};
}

// Assumption 3: Δ(t) piecewise constant in [δ_m, 1] with a dwell time.
void CheckSchedule(const DesignInputs& in, DesignReport& r) {
  r.schedule_error = in.schedule.Validate();
  r.assumption3_holds = r.schedule_error == model::ScheduleError::kOk;
  r.delta_min = in.delta_min;
  r.min_dwell_s = in.schedule.min_dwell_s();
}

// Assumption 4 (x_d bounded, sampled over the horizon) and the tracking range.
void CheckReference(const DesignInputs& in, DesignReport& r) {
  for (int i = 0; i <= kTrajectorySamples; ++i) {
    const auto ref = ReferenceAt(in, i);
    r.sup_xd_rad = std::max(r.sup_xd_rad, std::fabs(ref.position_rad));
    r.sup_xd_dot_rad_s = std::max(r.sup_xd_dot_rad_s, std::fabs(ref.velocity_rad_s));
    r.sup_xd_ddot_rad_s2 = std::max(r.sup_xd_ddot_rad_s2, std::fabs(ref.acceleration_rad_s2));
  }
  r.assumption4_holds = std::isfinite(r.sup_xd_rad) && std::isfinite(r.sup_xd_dot_rad_s) &&
                        std::isfinite(r.sup_xd_ddot_rad_s2);
  const double initial_error =
      std::fabs(in.initial.position_rad - in.reference.At(0.0).position_rad);
  r.tracking_range_rad = r.sup_xd_rad + initial_error;
}

// The g the law's regressor uses.
const model::RestoringForce<double>& ControllerG(const DesignInputs& in) {
  return in.kind == ControllerKind::kPd ? in.pd.g : in.controller.g;
}

// Assumption 1, and the range of x over which g enters the input bounds.
RestoringSups CheckRestoring(const DesignInputs& in, DesignReport& r) {
  const auto& p = in.plant;
  const model::RestoringForce<double>& g_ctrl = ControllerG(in);
  r.restoring_bounded = p.g.Bound() >= 0.0 || p.alpha_Nm == 0.0;
  r.restoring_bound_Nm =
      r.restoring_bounded ? std::fabs(p.alpha_Nm) * std::max(0.0, p.g.Bound()) : kInf;
  if (g_ctrl.Bound() >= 0.0) {
    r.position_range = PositionRange::kAnyPosition;
    r.reach_rad = kInf;
  } else {
    const double m = p.inertia_kg_m2;
    const double x0 = in.initial.position_rad, v0 = in.initial.velocity_rad_s;
    // The oscillator argument needs the plant's own restoring force to be α·x.
    const bool spring = p.g.shape == model::RestoringShape::kLinear && p.alpha_Nm > 0.0;
    const double free = spring ? std::sqrt(x0 * x0 + m * v0 * v0 / p.alpha_Nm) : kInf;
    r.reach_rad = free + ImpulseResponseL1(m, p.viscous_Nm_s_rad, p.alpha_Nm) *
                             (p.torque_limit_Nm + p.coulomb_Nm);
    r.position_range =
        std::isfinite(r.reach_rad) ? PositionRange::kPlantReach : PositionRange::kUnbounded;
  }
  r.g_sup = GSup(g_ctrl, r.reach_rad);
  return {r.g_sup, GSup(g_ctrl, r.tracking_range_rad)};
}

// Z00: τ = Y φ̂ − K_1 tanh(x̄) − K_2 tanh(ẋ), |Y| ≤ 1, φ̂ ∈ [0, B] by the projection.
ErrorLoop BoundZ00Input(const DesignInputs& in, DesignReport& r) {
  const auto& z = in.z00;
  r.m12_Nm = z.k1 + z.k2;
  r.feedforward_sup_Nm = std::fabs(z.phi_max);
  r.input_bound_Nm = r.feedforward_sup_Nm + r.m12_Nm;
  r.input_bound_tight_Nm = r.input_bound_tracking_Nm = r.input_bound_Nm;
  // tanh slope 1, on ẋ = ẋ̄ + ẋ_d
  return {in.plant.viscous_Nm_s_rad + z.k2, z.k1};
}

// The sups over the horizon of the regressor X = [ẍ_d, ẋ_d, tanh(β ẋ_d), g]:
// its squared norm and its weighted sum, with g over the reach and over the
// tracking range.
struct RegressorSups {
  double norm2 = 0.0, weighted = 0.0, norm2_track = 0.0, weighted_track = 0.0;
};

// Weights of |X_j|: SP-SD the estimate bounds M_aj (Σ|X_j| M_aj), PD
// |θ_nominal,j| (|X·θ| ≤ |X_1..3·θ_1..3| + |θ_4| sup|g|).
RegressorSups SupRegressor(const DesignInputs& in, const std::array<double, 4>& w, double beta,
                           RestoringSups g) {
  const bool pd = in.kind == ControllerKind::kPd;
  RegressorSups s;
  for (int i = 0; i <= kTrajectorySamples; ++i) {
    const auto ref = ReferenceAt(in, i);
    const double x1 = ref.acceleration_rad_s2, x2 = ref.velocity_rad_s;
    const double x3 = std::tanh(beta * ref.velocity_rad_s);
    const double n3 = x1 * x1 + x2 * x2 + x3 * x3;
    s.norm2 = std::max(s.norm2, n3 + g.reach * g.reach);
    s.norm2_track = std::max(s.norm2_track, n3 + g.tracking * g.tracking);
    const double head = pd ? std::fabs(x1 * in.pd.theta_nominal(0) + x2 * in.pd.theta_nominal(1) +
                                       x3 * in.pd.theta_nominal(2))
                           : std::fabs(x1) * w[0] + std::fabs(x2) * w[1] + std::fabs(x3) * w[2];
    s.weighted = std::max(s.weighted, head + g.reach * w[3]);
    s.weighted_track = std::max(s.weighted_track, head + g.tracking * w[3]);
  }
  return s;
}

// SP-SD: M_1 + M_2 + sup‖X‖·‖M_a‖ (and the tighter M_1 + M_2 + sup Σ|X_j| M_aj);
// PD: M_1 + M_2 + sup|X·θ_nominal|.
ErrorLoop BoundSaturatedInput(const DesignInputs& in, RestoringSups g, DesignReport& r) {
  const bool pd = in.kind == ControllerKind::kPd;
  const Saturation<double>& s1 = pd ? in.pd.sigma1 : in.controller.sigma1;
  const Saturation<double>& s2 = pd ? in.pd.sigma2 : in.controller.sigma2;
  const double k1 = pd ? in.pd.k1 : in.controller.k1, k2 = pd ? in.pd.k2 : in.controller.k2;
  const double beta = pd ? in.pd.beta : in.controller.beta;
  const double m12 = s1.Bound() + s2.Bound();
  r.m12_Nm = m12;
  std::array<double, 4> w{};
  for (int j = 0; j < 4; ++j) {
    w[j] = pd ? std::fabs(in.pd.theta_nominal(j)) : in.controller.sigma_a[j].Bound();
  }
  r.estimate_bounds = w;
  r.estimate_bound_norm = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2] + w[3] * w[3]);
  const RegressorSups sup = SupRegressor(in, w, beta, g);
  r.sup_regressor_norm = std::sqrt(sup.norm2);
  r.feedforward_sup_Nm = sup.weighted;
  r.input_bound_tight_Nm = m12 + sup.weighted;
  r.input_bound_Nm =
      pd ? r.input_bound_tight_Nm : m12 + r.sup_regressor_norm * r.estimate_bound_norm;
  r.input_bound_tracking_Nm =
      pd ? m12 + sup.weighted_track : m12 + std::sqrt(sup.norm2_track) * r.estimate_bound_norm;
  return {in.plant.viscous_Nm_s_rad + k2 * s2.MaxSlope(), k1 * s1.MaxSlope()};
}

// The input bound against the torque limit T.
void CheckInputMargin(DesignReport& r) {
  const double torque_limit = r.torque_limit_Nm;
  r.input_margin_Nm = torque_limit - r.input_bound_Nm;
  r.input_bound_ok = std::isfinite(r.input_bound_Nm) && r.input_margin_Nm > 0.0;
  r.input_bound_tight_ok =
      std::isfinite(r.input_bound_tight_Nm) && r.input_bound_tight_Nm < torque_limit;
}

// SP-SD: the ε bound (7) term by term, Assumption 2 and the estimate bounds'
// cover of θ*/δ_m, and whether the run is inside Proposition 1's conditions.
void CheckSpsd(const DesignInputs& in, DesignReport& r) {
  const auto& p = in.plant;
  const auto& c = in.controller;
  const double m = p.inertia_kg_m2, fv = p.viscous_Nm_s_rad, fc = p.coulomb_Nm;
  const double dm = in.delta_min;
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

// The phase the error loop loses over T_s + L, the largest T_s and L within
// kMaxPhaseLagRad, and what latency compensation leaves: the prediction
// removes L_c of the sample's age, so |L − L_c| counts (docs/timing.md).
void CheckSampling(const DesignInputs& in, ErrorLoop loop, DesignReport& r) {
  r.loop_pole_rad_s = FastestPole(in.plant.inertia_kg_m2, loop.damping, loop.stiffness);
  r.phase_lag_rad = r.loop_pole_rad_s * (in.period_s + in.latency_s);
  r.sampling_ok = !SamplingHeuristicWarns(r.loop_pole_rad_s, in.period_s, in.latency_s);
  const double lag_budget_s = kMaxPhaseLagRad / r.loop_pole_rad_s;
  r.max_period_s = std::max(0.0, lag_budget_s - in.latency_s);
  r.max_latency_s = std::max(0.0, lag_budget_s - in.period_s);
  r.compensation_latency_s = in.compensation_latency_s;
  r.compensation_needed = !r.sampling_ok;
  r.compensated_phase_lag_rad =
      r.loop_pole_rad_s * (in.period_s + std::fabs(in.latency_s - in.compensation_latency_s));
  r.compensation_enough = !(r.compensated_phase_lag_rad > kMaxPhaseLagRad);
}

}  // namespace

DesignReport CheckDesign(const DesignInputs& in) {
  DesignReport r;
  CopyPlant(in, r);
  CheckSchedule(in, r);
  CheckReference(in, r);
  const RestoringSups g = CheckRestoring(in, r);
  const ErrorLoop loop =
      in.kind == ControllerKind::kZ00 ? BoundZ00Input(in, r) : BoundSaturatedInput(in, g, r);
  CheckInputMargin(r);
  if (in.kind == ControllerKind::kSpsd) CheckSpsd(in, r);
  CheckSampling(in, loop, r);
  return r;
}

}  // namespace hil::control
