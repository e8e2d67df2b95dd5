#include "common/config/reference_csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <system_error>

#include "common/config/field_reader.hpp"
#include "common/config/toml_reader.hpp"

namespace hil::config {

namespace {

std::string Trimmed(const std::string& s) {
  const std::size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const std::size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// A finite number filling all of `cell`.
bool ParseCell(const std::string& cell, double* v) {
  const std::string c = Trimmed(cell);
  if (c.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(c.c_str(), &end);
  return end == c.c_str() + c.size() && errno == 0 && std::isfinite(*v);
}

// One data line's reason for refusal, "" if the row (t, x) is good.
std::string RowError(const std::string& line, const ReferenceTableData& d, double max_step_s,
                     double max_abs_rad, double* t, double* x) {
  const std::size_t comma = line.find(',');
  if (comma == std::string::npos || line.find(',', comma + 1) != std::string::npos) {
    return "expected two comma-separated numbers \"t_s,x_d_rad\"";
  }
  if (!ParseCell(line.substr(0, comma), t)) return "t_s is not a finite number";
  if (!ParseCell(line.substr(comma + 1), x)) return "x_d_rad is not a finite number";
  if (*t < 0.0) return "t_s = " + NumberText(*t) + " must be >= 0";
  if (!(std::fabs(*x) <= max_abs_rad)) {
    return "x_d_rad = " + NumberText(*x) + " beyond +-" + NumberText(max_abs_rad) + " rad";
  }
  if (d.time_s.empty()) return "";
  const double step = *t - d.time_s.back();
  if (!(step >= kMinReferenceRowStepS)) {
    return "t_s = " + NumberText(*t) + " is not after the previous row's " +
           NumberText(d.time_s.back()) +
           " s (times must increase by >= " + NumberText(kMinReferenceRowStepS) + " s)";
  }
  if (step > max_step_s) {
    return "step of " + NumberText(step) + " s from the previous row exceeds " +
           "table_max_step_s = " + NumberText(max_step_s) + " s (the table is too coarse)";
  }
  return "";
}

void FillVelocities(ReferenceTableData* d) {
  const std::size_t n = d->time_s.size();
  d->velocity_rad_s.assign(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    d->velocity_rad_s[i] =
        (d->position_rad[i + 1] - d->position_rad[i - 1]) / (d->time_s[i + 1] - d->time_s[i - 1]);
  }
}

}  // namespace

std::optional<std::string> ParseReferenceCsv(const std::string& text, const std::string& file,
                                             double max_step_s, double max_abs_rad,
                                             ReferenceTableData* out) {
  ReferenceTableData d;
  d.file = file;
  std::istringstream in(text);
  std::string raw;
  bool header_allowed = true;
  for (std::size_t line_no = 1; std::getline(in, raw); ++line_no) {
    const std::string line = Trimmed(raw);
    if (line.empty() || line[0] == '#') continue;
    const std::string at = file + ":" + std::to_string(line_no) + ": ";
    if (header_allowed) {
      header_allowed = false;
      std::string compact;
      for (const char c : line) {
        if (c != ' ' && c != '\t') compact += c;
      }
      if (compact == "t_s,x_d_rad") continue;
    }
    if (d.time_s.size() >= kMaxReferenceRows) {
      return at + "more than " + std::to_string(kMaxReferenceRows) + " rows";
    }
    double t = 0.0, x = 0.0;
    const std::string why = RowError(line, d, max_step_s, max_abs_rad, &t, &x);
    if (!why.empty()) return at + why;
    d.time_s.push_back(t);
    d.position_rad.push_back(x);
  }
  if (d.time_s.size() < 2) {
    return file + ": needs at least 2 rows \"t_s,x_d_rad\" (has " +
           std::to_string(d.time_s.size()) + ")";
  }
  FillVelocities(&d);
  *out = std::move(d);
  return std::nullopt;
}

std::optional<std::string> ReadReferenceCsv(const std::string& path, double max_step_s,
                                            double max_abs_rad, ReferenceTableData* out) {
  // A FIFO or socket would block the loader: only a regular file (or a
  // link to one) is read; ReadSpecText names the other cases.
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st) &&
      !std::filesystem::is_directory(st) && !std::filesystem::is_character_file(st) &&
      !std::filesystem::is_block_file(st)) {
    return path + ": is not a regular file";
  }
  ConfigError error;
  const std::optional<std::string> text = ReadSpecText(path, "reference table (CSV)", &error);
  if (!text) return path + ": " + error.reason;
  return ParseReferenceCsv(*text, path, max_step_s, max_abs_rad, out);
}

}  // namespace hil::config
