// log.csv and metrics.json: the run's record, in one format for hil-sim and
// hil-plant. Rows are kept in memory (reserved before the run) and written at
// the end, so the loop does no I/O and a failed run leaves nothing half-written.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "hil_plant/core/run_metrics.hpp"

namespace hil::plant {

struct LogRow {
  double t_s;
  double x_rad;
  double x_d_rad;
  double xdot_rad_s;
  double xdot_d_rad_s;
  double u_Nm;
  double tau_Nm;
  double delta;
  double theta_hat[4];
  double latency_s;  // command latency (real-time runs); NaN when not measured
};

class RunLog {
 public:
  void Reserve(std::size_t rows) { rows_.reserve(rows); }
  // Never reallocates past the reservation: extra rows are counted, dropped.
  void Push(const LogRow& r) {
    if (rows_.size() < rows_.capacity()) {
      rows_.push_back(r);
    } else {
      ++dropped_;
    }
  }
  [[nodiscard]] const std::vector<LogRow>& rows() const { return rows_; }
  [[nodiscard]] uint64_t dropped() const { return dropped_; }
  void set_with_latency(bool on) { with_latency_ = on; }

  // Writes the CSV; false (with errno-based reason in *error) on failure.
  [[nodiscard]] bool WriteCsv(const std::string& path, std::string* error) const;

 private:
  std::vector<LogRow> rows_;
  uint64_t dropped_ = 0;
  bool with_latency_ = false;
};

// A small ordered JSON object writer: enough for metrics.json.
class JsonObject {
 public:
  JsonObject& Number(const std::string& key, double v);
  JsonObject& Integer(const std::string& key, int64_t v);
  JsonObject& Bool(const std::string& key, bool v);
  JsonObject& String(const std::string& key, const std::string& v);
  JsonObject& Object(const std::string& key, const JsonObject& v);
  JsonObject& NumberArray(const std::string& key, const std::vector<double>& v);
  [[nodiscard]] std::string Dump(int indent = 0) const;

 private:
  JsonObject& Raw(const std::string& key, std::string encoded);
  std::vector<std::pair<std::string, std::string>> items_;  // key, encoded value
};

// Adds the standard metrics keys (see README) to `json`.
void AddMetrics(JsonObject& json, const MetricsSummary& m);

[[nodiscard]] bool WriteTextFile(const std::string& path, const std::string& text,
                                 std::string* error);

}  // namespace hil::plant
