#include "hil_plant/core/run_log.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace hil::plant {

namespace {

std::string FormatNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

}  // namespace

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
    std::fputc('\n', f);
  }
  const bool ok = std::fflush(f) == 0 && !std::ferror(f);
  const int saved = errno;
  std::fclose(f);
  if (!ok && error) *error = path + ": " + std::strerror(saved);
  return ok;
}

JsonObject& JsonObject::Raw(const std::string& key, std::string encoded) {
  items_.emplace_back(key, std::move(encoded));
  return *this;
}
JsonObject& JsonObject::Number(const std::string& key, double v) {
  return Raw(key, FormatNumber(v));
}
JsonObject& JsonObject::Integer(const std::string& key, int64_t v) {
  return Raw(key, std::to_string(v));
}
JsonObject& JsonObject::Bool(const std::string& key, bool v) {
  return Raw(key, v ? "true" : "false");
}
JsonObject& JsonObject::String(const std::string& key, const std::string& v) {
  return Raw(key, Quote(v));
}
JsonObject& JsonObject::NumberArray(const std::string& key, const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + FormatNumber(v[i]);
  return Raw(key, s + "]");
}
JsonObject& JsonObject::Object(const std::string& key, const JsonObject& v) {
  return Raw(key, v.Dump());
}

// Nested objects are stored already encoded; Dump re-indents their lines.
std::string JsonObject::Dump(int indent) const {
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  std::string out = "{\n";
  for (std::size_t i = 0; i < items_.size(); ++i) {
    std::string value;
    for (char c : items_[i].second) {
      value += c;
      if (c == '\n') value += pad;
    }
    out += pad + Quote(items_[i].first) + ": " + value;
    out += i + 1 < items_.size() ? ",\n" : "\n";
  }
  return out + std::string(static_cast<std::size_t>(indent), ' ') + "}";
}

void AddMetrics(JsonObject& json, const MetricsSummary& m) {
  json.Integer("periods", static_cast<int64_t>(m.periods))
      .Number("rms_error_rad", m.rms_error_rad)
      .Number("rms_error_after_5s_rad", m.rms_error_after_5s_rad)
      .Number("max_abs_error_after_5s_rad", m.max_abs_error_after_5s_rad)
      .Number("peak_abs_u_Nm", m.peak_abs_u_Nm)
      .Number("peak_abs_tau_Nm", m.peak_abs_tau_Nm)
      .Number("saturated_fraction", m.saturated_fraction)
      .Number("final_abs_error_rad", m.final_abs_error_rad)
      .Number("mean_abs_u_healthy_Nm", m.mean_abs_u_healthy_Nm)
      .Number("mean_abs_u_faulty_Nm", m.mean_abs_u_faulty_Nm);
}

bool WriteTextFile(const std::string& path, const std::string& text, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) {
    if (error) *error = path + ": " + std::strerror(errno);
    return false;
  }
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() &&
                  std::fputc('\n', f) != EOF && std::fflush(f) == 0;
  std::fclose(f);
  if (!ok && error) *error = path + ": write failed";
  return ok;
}

}  // namespace hil::plant
