// log.csv and metrics.json: the run's record, in one format for hil-sim and
// hil-plant. Rows are kept in memory (reserved before the run) and written at
// the end, so the loop does no I/O and a failed run leaves nothing half-written.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/host/output_files.hpp"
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

// Adds the standard metrics keys (see README) to `json`.
void AddMetrics(host::Json& json, const MetricsSummary& m);

}  // namespace hil::plant
