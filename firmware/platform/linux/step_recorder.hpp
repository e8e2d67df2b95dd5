// hil-firmware's per-step record (firmware.csv: step, u, θ̂), written as the
// run goes: OnStep hands each row to a preallocated queue (never allocates,
// never blocks; a full queue counts the row as dropped) and a writer thread
// appends it to firmware.csv.part, renamed firmware.csv by Finish()
// (common/host/csv_stream.hpp). A killed firmware leaves firmware.csv.part
// with every step but the last ~50 ms, as complete rows.
#pragma once

#include <cstdint>
#include <string>

#include "common/host/csv_stream.hpp"
#include "firmware/app/control_task.hpp"

namespace hil::firmware {

struct StepRow {
  uint32_t step;
  double u_Nm;
  double theta_hat[4];
  bool safe;  // the task's safe state after this step (u = 0)
};

inline constexpr const char* kStepCsvHeader = "step,u_Nm,theta_hat1,theta_hat2,theta_hat3,theta_hat4,safe";

/// One firmware.csv row, newline included (shortest round-trip doubles).
struct StepRowFormat {
  char* Append(const StepRow& r, char* out, char* end) const {
    out = host::AppendUint(out, end, r.step);
    *out++ = ',';
    out = host::AppendDouble(out, end, r.u_Nm);
    for (const double v : r.theta_hat) {
      *out++ = ',';
      out = host::AppendDouble(out, end, v);
    }
    *out++ = ',';
    *out++ = r.safe ? '1' : '0';
    *out++ = '\n';
    return out;
  }
};

class StepRecorder final : public app::StepObserver {
 public:
  explicit StepRecorder(std::size_t queue_rows) : writer_(queue_rows, StepRowFormat{}) {}

  /// Opens DIR/firmware.csv(.part) and starts the writer; without a Start
  /// nothing is recorded (no --out) and nothing counts as dropped.
  [[nodiscard]] host::Status Start(const std::string& path) {
    host::Status s = writer_.Start(path, kStepCsvHeader);
    started_ = s.ok();
    return s;
  }

  void OnStep(uint32_t step, const control::ControlLawOutput& out, bool safe) override {
    if (!started_) return;
    (void)writer_.Push(
        {step, out.u_Nm,
         {out.theta_hat[0], out.theta_hat[1], out.theta_hat[2], out.theta_hat[3]}, safe});
  }

  /// Writes the queued rows and renames the file; the I/O error if any.
  [[nodiscard]] host::Status Finish() { return writer_.Finish(); }

  [[nodiscard]] uint64_t rows() const { return writer_.rows(); }
  [[nodiscard]] uint64_t dropped() const { return writer_.dropped(); }

 private:
  host::RowWriter<StepRow, StepRowFormat> writer_;
  bool started_ = false;
};

}  // namespace hil::firmware
