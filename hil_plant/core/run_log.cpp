#include "hil_plant/core/run_log.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace hil::plant {

bool RunLog::WriteCsv(const std::string& path, std::string* error) const {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) {
    if (error) *error = path + ": " + std::strerror(errno);
    return false;
  }
  std::fputs(
      "t_s,x_rad,x_d_rad,x_err_rad,xdot_rad_s,xdot_d_rad_s,u_Nm,tau_Nm,delta,"
      "theta_hat1,theta_hat2,theta_hat3,theta_hat4",
      f);
  if (with_latency_) std::fputs(",latency_s", f);
  std::fputs(",plant_safe", f);  // 1: the drive's supervision reaction (no fresh Command)
  std::fputc('\n', f);
  for (const LogRow& r : rows_) {
    std::fprintf(f, "%.6f,%.9g,%.9g,%.6e,%.9g,%.9g,%.9g,%.9g,%.4f,%.9g,%.9g,%.9g,%.9g", r.t_s,
                 r.x_rad, r.x_d_rad, r.x_rad - r.x_d_rad, r.xdot_rad_s, r.xdot_d_rad_s, r.u_Nm,
                 r.tau_Nm, r.delta, r.theta_hat[0], r.theta_hat[1], r.theta_hat[2],
                 r.theta_hat[3]);
    if (with_latency_) {
      if (std::isfinite(r.latency_s)) {
        std::fprintf(f, ",%.9g", r.latency_s);
      } else {
        std::fputs(",", f);
      }
    }
    std::fputs(r.plant_safe ? ",1" : ",0", f);
    std::fputc('\n', f);
  }
  const bool ok = std::fflush(f) == 0 && !std::ferror(f);
  const int saved = errno;
  std::fclose(f);
  if (!ok && error) *error = path + ": " + std::strerror(saved);
  return ok;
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
}

}  // namespace hil::plant
