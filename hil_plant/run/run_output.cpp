#include "hil_plant/run/run_output.hpp"

#include <cstdio>
#include <string>

#include "hil_plant/run/design_report.hpp"

namespace hil::plant {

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

host::Status WriteRunDirectory(const std::string& dir, const config::Scenario& s,
                               const RunDescription& run, const MetricsSummary& m,
                               const LogCounts& log, const host::Json* timing) {
  if (host::Status made = host::MakeDirectory(dir); !made) return made;
  host::Json j;
  j["scenario"] = s.controller.name;
  j["scenario_file"] = s.file;
  j["controller"] = control::ToString(s.controller.kind);
  j["mode"] = run.mode;
  j["scalar"] = run.scalar;
  j["control_rate_hz"] = run.control_rate_hz;
  j["command_latency_s"] = run.command_latency_s;
  j["duration_s"] = run.duration_s;
  j["run_status"] = run.status;
  j["T_Nm"] = s.plant.params.torque_limit_Nm;
  AddMetrics(j, m);
  j["log_rows"] = log.rows;
  j["log_rows_dropped"] = log.dropped;
  j["record_complete"] = log.dropped == 0;
  j["design"] = DesignJson(
      control::CheckDesign(DesignInputsFor(s, run.control_rate_hz, run.command_latency_s)));
  if (timing) j["timing"] = *timing;
  return host::WriteJsonFile(dir + "/metrics.json", j);
}

}  // namespace hil::plant
