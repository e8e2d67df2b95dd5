#include "hil_plant/run/run_log.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace hil::plant {

std::string LogCsvHeader(bool with_latency) {
  std::string h =
      "t_s,x_rad,x_d_rad,x_err_rad,xdot_rad_s,xdot_d_rad_s,u_Nm,tau_Nm,delta,"
      "theta_hat1,theta_hat2,theta_hat3,theta_hat4";
  if (with_latency) h += ",latency_s";
  h += ",plant_safe";  // 1: the drive's supervision reaction (no fresh Command)
  return h;
}

char* FormatLogRow(const LogRow& r, bool with_latency, char* out, char* end) {
  using host::AppendDouble;
  const double values[] = {r.t_s,          r.x_rad,          r.x_d_rad,
                           r.x_rad - r.x_d_rad, r.xdot_rad_s, r.xdot_d_rad_s,
                           r.u_Nm,         r.tau_Nm,         r.delta,
                           r.theta_hat[0], r.theta_hat[1],   r.theta_hat[2],
                           r.theta_hat[3]};
  bool first = true;
  for (const double v : values) {
    if (!first) *out++ = ',';
    first = false;
    out = AppendDouble(out, end, v);
  }
  if (with_latency) {
    *out++ = ',';
    if (std::isfinite(r.latency_s)) out = AppendDouble(out, end, r.latency_s);  // else empty
  }
  *out++ = ',';
  *out++ = r.plant_safe ? '1' : '0';
  *out++ = '\n';
  return out;
}

namespace {

// KEY: the figure, or null and KEY_reason when its window holds no period.
void AddFigure(host::Json& json, const std::string& key, const Figure& value,
               const char* reason) {
  if (value) {
    json[key] = host::NumberOrNull(*value);
  } else {
    json[key] = nullptr;
    json[key + "_reason"] = reason;
  }
}

}  // namespace

void AddMetrics(host::Json& json, const MetricsSummary& m) {
  json["periods"] = m.periods;
  json["periods_after_5s"] = m.periods_after_5s;
  const char* no_period = "no period run";
  AddFigure(json, "rms_error_rad", m.rms_error_rad, no_period);
  AddFigure(json, "rms_error_after_5s_rad", m.rms_error_after_5s_rad, "no period after 5 s");
  AddFigure(json, "max_abs_error_after_5s_rad", m.max_abs_error_after_5s_rad,
            "no period after 5 s");
  AddFigure(json, "peak_abs_u_Nm", m.peak_abs_u_Nm, no_period);
  AddFigure(json, "peak_abs_tau_Nm", m.peak_abs_tau_Nm, no_period);
  AddFigure(json, "saturated_fraction", m.saturated_fraction, no_period);
  AddFigure(json, "final_abs_error_rad", m.final_abs_error_rad, no_period);
  AddFigure(json, "mean_abs_u_healthy_Nm", m.mean_abs_u_healthy_Nm,
            "no period after 5 s with delta = 1");
  AddFigure(json, "mean_abs_u_faulty_Nm", m.mean_abs_u_faulty_Nm,
            "no period after 5 s with delta < 1");
  const SensorFaultPeriods& f = m.sensor_fault_periods;
  json["sensor_fault_periods"] = {{"stuck", f.stuck}, {"spike", f.spike}, {"nan", f.nan},
                                  {"bias", f.bias},   {"noise", f.noise}, {"dropout", f.dropout}};
}

}  // namespace hil::plant
