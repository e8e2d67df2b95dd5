#include "hil_plant/core/run_output.hpp"

#include <cstdio>
#include <string>
#include <sstream>

namespace hil::plant {

control::DesignInputs DesignInputsFor(const config::Scenario& s, double control_rate_hz,
                                      double latency_s) {
  control::DesignInputs in;
  in.plant = s.plant.params;
  in.controller = s.controller.spsd;
  in.reference = s.controller.reference;
  in.delta_min = s.plant.schedule.delta_min();
  in.duration_s = s.controller.run.duration_s;
  in.period_s = 1.0 / control_rate_hz;
  in.latency_s = latency_s;
  return in;
}

host::Json DesignJson(const control::DesignReport& r) {
  using host::NumberOrNull;
  host::Json j;
  j["epsilon_bound_terms"] = {NumberOrNull(r.epsilon_terms[0]), NumberOrNull(r.epsilon_terms[1]),
                              NumberOrNull(r.epsilon_terms[2])};
  j["epsilon_bound"] = NumberOrNull(r.epsilon_max);
  j["epsilon"] = NumberOrNull(r.epsilon);
  j["epsilon_within_bound"] = r.epsilon_ok;
  j["sup_regressor_norm"] = NumberOrNull(r.sup_regressor_norm);
  j["estimate_bound_norm"] = NumberOrNull(r.estimate_bound_norm);
  j["input_bound_Nm"] = NumberOrNull(r.input_bound_Nm);
  j["input_margin_Nm"] = NumberOrNull(r.input_margin_Nm);
  j["input_bound_within_T"] = r.input_bound_ok;
  j["input_bound_tight_Nm"] = NumberOrNull(r.input_bound_tight_Nm);
  j["input_bound_tight_within_T"] = r.input_bound_tight_ok;
  j["estimate_bounds_cover_theta_over_delta_min"] = {
      r.estimate_covers[0] ? 1.0 : 0.0, r.estimate_covers[1] ? 1.0 : 0.0,
      r.estimate_covers[2] ? 1.0 : 0.0, r.estimate_covers[3] ? 1.0 : 0.0};
  j["restoring_force_bounded"] = r.restoring_bounded;
  j["guaranteed"] = r.guaranteed;
  j["loop_pole_rad_s"] = NumberOrNull(r.loop_pole_rad_s);
  j["phase_lag_rad"] = NumberOrNull(r.phase_lag_rad);
  j["phase_lag_limit_rad"] = control::kMaxPhaseLagRad;
  j["sampling_ok"] = r.sampling_ok;
  j["max_period_s"] = NumberOrNull(r.max_period_s);
  j["max_latency_s"] = NumberOrNull(r.max_latency_s);
  return j;
}

std::string DesignText(const control::DesignReport& r) {
  char b[1024];
  std::ostringstream o;
  std::snprintf(b, sizeof b,
                "design: epsilon = %.4g, bound (7) = %.4g (terms %.4g, %.4g, %.4g): %s\n", r.epsilon,
                r.epsilon_max, r.epsilon_terms[0], r.epsilon_terms[1], r.epsilon_terms[2],
                r.epsilon_ok ? "within" : "EXCEEDS the bound (outside Proposition 1)");
  o << b;
  std::snprintf(b, sizeof b,
                "design: input bound M1+M2+sup|X|*|Ma| = %.4g N*m, margin to T %.4g N*m: %s; "
                "tighter bound %.4g N*m: %s\n",
                r.input_bound_Nm, r.input_margin_Nm,
                r.input_bound_ok ? "guaranteed below T" : "NOT guaranteed",
                r.input_bound_tight_Nm, r.input_bound_tight_ok ? "below T" : "not below T");
  o << b;
  std::snprintf(b, sizeof b, "design: estimate bounds cover theta*/delta_min: [%s %s %s %s]\n",
                r.estimate_covers[0] ? "yes" : "no", r.estimate_covers[1] ? "yes" : "no",
                r.estimate_covers[2] ? "yes" : "no", r.estimate_covers[3] ? "yes" : "no");
  o << b;
  std::snprintf(b, sizeof b,
                "design: loop pole %.4g rad/s, phase lag w*(Ts/2+L) = %.3g rad (limit %.2g): %s"
                " (max period %.3g ms at this latency, max latency %.3g ms at this rate)\n",
                r.loop_pole_rad_s, r.phase_lag_rad, control::kMaxPhaseLagRad,
                r.sampling_ok ? "ok" : "WARNING: rate/latency outside the loop's range",
                r.max_period_s * 1e3, r.max_latency_s * 1e3);
  o << b;
  o << "design: inside the paper's guarantees: " << (r.guaranteed ? "yes" : "no") << "\n";
  return o.str();
}

namespace {

// "%.3e UNIT" of a figure, or `absent` when its window holds no period.
std::string FigureText(const Figure& v, const char* format, const char* absent) {
  if (!v) return absent;
  char b[64];
  std::snprintf(b, sizeof b, format, *v);
  return b;
}

}  // namespace

std::string MetricsText(const MetricsSummary& m, double torque_limit_Nm) {
  if (m.periods == 0) return "no period run: no figures\n";
  const char* short_run = "n/a (run shorter than 5 s)";
  const std::string after = m.rms_error_after_5s_rad
                                ? FigureText(m.rms_error_after_5s_rad, "%.3e rad", "") +
                                      ", max after 5 s " +
                                      FigureText(m.max_abs_error_after_5s_rad, "%.3e rad", "")
                                : short_run;
  char b[512];
  std::snprintf(b, sizeof b,
                "rms x_err %.3e rad (after 5 s %s), final %.3e rad\n"
                "peak |u| %.4g N*m, peak |tau| %.4g N*m (T = %.4g N*m), saturated %.3f %% of "
                "%llu periods\n",
                *m.rms_error_rad, after.c_str(), *m.final_abs_error_rad, *m.peak_abs_u_Nm,
                *m.peak_abs_tau_Nm, torque_limit_Nm, 100.0 * *m.saturated_fraction,
                static_cast<unsigned long long>(m.periods));
  return b;
}

bool WriteRunDirectory(const std::string& dir, const config::Scenario& s,
                       const RunDescription& run, const MetricsSummary& m, const RunLog& log,
                       const host::Json* timing, std::string* error) {
  if (!host::MakeDirectory(dir, error)) return false;
  host::Json j;
  j["scenario"] = s.controller.name;
  j["scenario_file"] = s.file;
  j["controller"] = control::ToString(s.controller.kind);
  j["mode"] = run.mode;
  j["scalar"] = run.scalar;
  j["control_rate_hz"] = run.control_rate_hz;
  j["command_latency_s"] = run.command_latency_s;
  j["duration_s"] = run.duration_s;
  j["T_Nm"] = s.plant.params.torque_limit_Nm;
  AddMetrics(j, m);
  j["log_rows"] = log.rows().size();
  j["log_rows_dropped"] = log.dropped();
  if (s.controller.kind == control::ControllerKind::kSpsd) {
    j["design"] = DesignJson(
        control::CheckDesign(DesignInputsFor(s, run.control_rate_hz, run.command_latency_s)));
  }
  if (timing) j["timing"] = *timing;
  return log.WriteCsv(dir + "/log.csv", error) &&
         host::WriteJsonFile(dir + "/metrics.json", j, error);
}

}  // namespace hil::plant
