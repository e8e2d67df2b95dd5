#include "hil_plant/core/run_output.hpp"

#include <cstdio>
#include <filesystem>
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

JsonObject DesignJson(const control::DesignReport& r) {
  JsonObject j;
  j.NumberArray("epsilon_bound_terms",
                {r.epsilon_terms[0], r.epsilon_terms[1], r.epsilon_terms[2]})
      .Number("epsilon_bound", r.epsilon_max)
      .Number("epsilon", r.epsilon)
      .Bool("epsilon_within_bound", r.epsilon_ok)
      .Number("sup_regressor_norm", r.sup_regressor_norm)
      .Number("estimate_bound_norm", r.estimate_bound_norm)
      .Number("input_bound_Nm", r.input_bound_Nm)
      .Number("input_margin_Nm", r.input_margin_Nm)
      .Bool("input_bound_within_T", r.input_bound_ok)
      .Number("input_bound_tight_Nm", r.input_bound_tight_Nm)
      .Bool("input_bound_tight_within_T", r.input_bound_tight_ok)
      .NumberArray("estimate_bounds_cover_theta_over_delta_min",
                   {double(r.estimate_covers[0]), double(r.estimate_covers[1]),
                    double(r.estimate_covers[2]), double(r.estimate_covers[3])})
      .Bool("restoring_force_bounded", r.restoring_bounded)
      .Bool("guaranteed", r.guaranteed)
      .Number("loop_pole_rad_s", r.loop_pole_rad_s)
      .Number("phase_lag_rad", r.phase_lag_rad)
      .Number("phase_lag_limit_rad", control::kMaxPhaseLagRad)
      .Bool("sampling_ok", r.sampling_ok)
      .Number("max_period_s", r.max_period_s)
      .Number("max_latency_s", r.max_latency_s);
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

std::string MetricsText(const MetricsSummary& m, double torque_limit_Nm) {
  char b[512];
  std::snprintf(b, sizeof b,
                "rms x_err %.3e rad (after 5 s %.3e, max after 5 s %.3e), final %.3e rad\n"
                "peak |u| %.4g N*m, peak |tau| %.4g N*m (T = %.4g), saturated %.3f %% of %llu "
                "periods\n",
                m.rms_error_rad, m.rms_error_after_5s_rad, m.max_abs_error_after_5s_rad,
                m.final_abs_error_rad, m.peak_abs_u_Nm, m.peak_abs_tau_Nm, torque_limit_Nm,
                100.0 * m.saturated_fraction, static_cast<unsigned long long>(m.periods));
  return b;
}

bool WriteRunDirectory(const std::string& dir, const config::Scenario& s,
                       const RunDescription& run, const MetricsSummary& m, const RunLog& log,
                       const JsonObject* timing, std::string* error) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    if (error) *error = dir + ": " + ec.message();
    return false;
  }
  JsonObject j;
  j.String("scenario", s.controller.name)
      .String("scenario_file", s.file)
      .String("controller", control::ToString(s.controller.kind))
      .String("mode", run.mode)
      .String("scalar", run.scalar)
      .Number("control_rate_hz", run.control_rate_hz)
      .Number("command_latency_s", run.command_latency_s)
      .Number("duration_s", run.duration_s)
      .Number("T_Nm", s.plant.params.torque_limit_Nm);
  AddMetrics(j, m);
  j.Integer("log_rows", static_cast<int64_t>(log.rows().size()))
      .Integer("log_rows_dropped", static_cast<int64_t>(log.dropped()));
  if (s.controller.kind == control::ControllerKind::kSpsd) {
    j.Object("design", DesignJson(control::CheckDesign(
                           DesignInputsFor(s, run.control_rate_hz, run.command_latency_s))));
  }
  if (timing) j.Object("timing", *timing);
  return log.WriteCsv(dir + "/log.csv", error) &&
         WriteTextFile(dir + "/metrics.json", j.Dump(), error);
}

}  // namespace hil::plant
