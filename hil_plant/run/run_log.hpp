// log.csv and metrics.json: the run's record, in one format for hil-sim and
// hil-plant. Rows go to a LogSink: in memory (RunLog: tests, the sweep), or
// log.csv as the run goes (LogStream: through the allocation-free queue of
// common/host/csv_stream.hpp to a writer thread; hil-plant drops a row when
// it is full, hil-sim waits), so that a killed run keeps every row but the
// last ~50 ms.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/host/csv_stream.hpp"
#include "common/host/output_files.hpp"
#include "common/model/reference.hpp"
#include "hil_plant/emulator/plant_emulator.hpp"
#include "hil_plant/emulator/run_metrics.hpp"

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

/// Where RunRecorder puts the log's rows. Push must not allocate (after a
/// Reserve of the run's rows, for a sink in memory).
class LogSink {
 public:
  virtual ~LogSink() = default;
  virtual void Reserve(std::size_t /*rows*/) {}
  virtual void Push(const LogRow& r) = 0;
};

/// log.csv's header and one row (newline included), shortest round-trip
/// text for every double (std::to_chars), so that two runs' logs are
/// bit-identical exactly when their numbers are. `end` bounds the row
/// (CsvFile::kMaxRowBytes is ample).
[[nodiscard]] std::string LogCsvHeader(bool with_latency);
char* FormatLogRow(const LogRow& r, bool with_latency, char* out, char* end);

/// The rows in memory, reserved before the run.
class RunLog final : public LogSink {
 public:
  void Reserve(std::size_t rows) override { rows_.reserve(rows); }
  // Never reallocates past the reservation: extra rows are counted, dropped.
  void Push(const LogRow& r) override {
    if (rows_.size() < rows_.capacity()) {
      rows_.push_back(r);
    } else {
      ++dropped_;
    }
  }
  [[nodiscard]] const std::vector<LogRow>& rows() const { return rows_; }
  [[nodiscard]] uint64_t dropped() const { return dropped_; }

 private:
  std::vector<LogRow> rows_;
  uint64_t dropped_ = 0;
};

/// What the run directory's metrics.json says of log.csv.
struct LogCounts {
  uint64_t rows = 0;     // rows in log.csv
  uint64_t dropped = 0;  // rows lost (a full queue, an I/O error)
};

/// log.csv written by a writer thread from a preallocated queue, formatted
/// there, on another core. hil-plant (kDropWhenFull): the loop never blocks
/// on the disk, a full queue drops the row, counted. hil-sim (kWaitWhenFull):
/// the engine waits for the writer rather than lose a row.
class LogStream final : public LogSink {
 public:
  enum class WhenFull { kDrop, kWait };
  struct Format {
    bool with_latency;
    char* Append(const LogRow& r, char* out, char* end) const {
      return FormatLogRow(r, with_latency, out, end);
    }
  };
  LogStream(std::size_t queue_rows, bool with_latency, WhenFull when_full = WhenFull::kDrop)
      : with_latency_(with_latency), wait_(when_full == WhenFull::kWait),
        writer_(queue_rows, Format{with_latency}) {
    writer_.SyncAsItGrows(wait_);  // hil-sim: may block on the disk, so durable as it grows
  }
  [[nodiscard]] host::Status Start(const std::string& path) {
    return writer_.Start(path, LogCsvHeader(with_latency_));
  }
  void Push(const LogRow& r) override {
    if (wait_) {
      (void)writer_.PushWaiting(r);
    } else {
      (void)writer_.Push(r);
    }
  }
  [[nodiscard]] host::Status Finish() { return writer_.Finish(); }
  [[nodiscard]] LogCounts counts() const { return {writer_.rows(), writer_.dropped()}; }

 private:
  bool with_latency_;
  bool wait_;
  host::RowWriter<LogRow, Format> writer_;
};

// Records each period of a run into its metrics (every period) and log
// (every stride-th), the same way in hil-sim and hil-plant. The log (if any)
// must have been reserved; Record never allocates.
class RunRecorder {
 public:
  RunRecorder(const model::ReferenceTrajectory<double>& reference, uint64_t log_stride,
              RunMetrics& metrics, LogSink* log)
      : reference_(reference), stride_(log_stride ? log_stride : 1), metrics_(metrics),
        log_(log) {}

  /// Period `rec` under command u [N·m]; θ̂ (4 values, or nullptr: not known
  /// on this side) and the measured command latency [s] (NaN: not measured).
  void Record(const PeriodRecord& rec, double u_Nm, const double* theta_hat, double latency_s) {
    const model::ReferenceSample<double> ref = reference_.At(rec.t_s);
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
  LogSink* log_;
};

// Adds the standard metrics keys (see README) to `json`.
void AddMetrics(host::Json& json, const MetricsSummary& m);

}  // namespace hil::plant
