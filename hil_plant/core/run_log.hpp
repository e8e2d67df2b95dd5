// log.csv and metrics.json: the run's record, in one format for hil-sim and
// hil-plant. Rows are kept in memory (reserved before the run) and written at
// the end, so the loop does no I/O and a failed run leaves nothing half-written.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/host/output_files.hpp"
#include "common/model/reference.hpp"
#include "hil_plant/core/plant_emulator.hpp"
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
  bool plant_safe;   // the drive's supervision held its safe reaction this period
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

// Records each period of a run into its metrics (every period) and log
// (every stride-th), the same way in hil-sim and hil-plant. The log (if any)
// must have been reserved; Record never allocates.
class RunRecorder {
 public:
  RunRecorder(const model::ReferenceTrajectory<double>& reference, uint64_t log_stride,
              RunMetrics& metrics, RunLog* log)
      : reference_(reference), stride_(log_stride ? log_stride : 1), metrics_(metrics),
        log_(log) {}

  /// Period `rec` under command u [N·m]; θ̂ (4 values, or nullptr: not known
  /// on this side) and the measured command latency [s] (NaN: not measured).
  void Record(const PeriodRecord& rec, double u_Nm, const double* theta_hat, double latency_s) {
    const control::ReferenceSample<double> ref = reference_.At(rec.t_s);
    if (rec.plant_safe) u_Nm = rec.u_Nm;  // the drive's own torque, not the held command
    AddPeriod(metrics_, rec, ref.position_rad, u_Nm);
    if (!log_ || rec.step % stride_ != 0) return;
    const double nan = std::nan("");
    LogRow row{rec.t_s, rec.start.position_rad, ref.position_rad, rec.start.velocity_rad_s,
               ref.velocity_rad_s, u_Nm, rec.tau_Nm, rec.delta, {nan, nan, nan, nan},
               latency_s, rec.plant_safe};
    if (theta_hat) {
      for (int j = 0; j < 4; ++j) row.theta_hat[j] = theta_hat[j];
    }
    log_->Push(row);
  }

  [[nodiscard]] RunMetrics& metrics() { return metrics_; }

 private:
  const model::ReferenceTrajectory<double>& reference_;
  uint64_t stride_;
  RunMetrics& metrics_;
  RunLog* log_;
};

// Adds the standard metrics keys (see README) to `json`.
void AddMetrics(host::Json& json, const MetricsSummary& m);

}  // namespace hil::plant
