#include "hil_plant/run/run_output.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "hil_plant/run/design_report.hpp"
#include "hil_plant/run/field_json.hpp"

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

std::string NonFiniteErrorReason(const MetricsSummary& m) {
  const auto finite = [](const Figure& f) { return !f || std::isfinite(*f); };
  if (finite(m.rms_error_rad) && finite(m.final_abs_error_rad)) return "";
  char b[160];
  std::snprintf(b, sizeof b,
                "the tracking error is not finite (rms %g rad, final %g rad): the run did not "
                "track its reference",
                m.rms_error_rad ? *m.rms_error_rad : 0.0,
                m.final_abs_error_rad ? *m.final_abs_error_rad : 0.0);
  return b;
}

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

host::Json ScenarioJson(const config::Scenario& s) {
  const config::ControllerSide& c = s.controller;
  host::Json law;
  law["kind"] = control::ToString(c.kind);
  switch (c.kind) {
    case control::ControllerKind::kSpsd:
      law["spsd"] = FieldsJson(c.spsd);
      break;
    case control::ControllerKind::kZ00:
      law["z00"] = FieldsJson(c.z00);
      break;
    case control::ControllerKind::kPd:
      law["pd"] = FieldsJson(c.pd);
      break;
  }
  law["latency_compensation"] = control::ToString(c.compensation);
  law["latency_compensation_s"] = c.compensation_latency_s;
  host::Json j;
  j["scenario"] = c.name;
  j["scenario_file"] = s.file;
  j["controller"] = law;
  j["reference"] = FieldsJson(c.reference);
  if (c.reference_table) {  // shape = "table": the CSV as resolved, and its rows
    j["reference"]["table_file"] = c.reference_table->file;
    j["reference"]["table_rows"] = c.reference_table->time_s.size();
  }
  j["run"] = FieldsJson(c.run);
  j["e2e"] = FieldsJson(c.e2e);
  j["plant"] = FieldsJson(s.plant.params);
  j["plant"]["initial"] = {s.plant.initial.position_rad, s.plant.initial.velocity_rad_s};
  host::Json schedule = host::Json::array();
  for (std::size_t i = 0; i < s.plant.schedule.size(); ++i) {
    schedule.push_back({s.plant.schedule.segment(i).start_s, s.plant.schedule.segment(i).delta});
  }
  j["fault"] = {{"schedule", schedule},
                {"delta_min", s.plant.schedule.delta_min()},
                {"min_dwell_s", s.plant.schedule.min_dwell_s()},
                {"max_jump", s.plant.schedule.max_jump()},
                {"bus", FieldsJson(s.plant.bus_faults)},
                {"sensor", FieldsJson(s.plant.sensor)}};
  j["supervision"] = FieldsJson(s.plant.supervision);
  return j;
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
  if (host::Status written = host::WriteJsonFile(dir + "/scenario.json", ScenarioJson(s));
      !written) {
    return written;
  }
  return host::WriteJsonFile(dir + "/metrics.json", j);
}

}  // namespace hil::plant
