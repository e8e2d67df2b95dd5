// hil-firmware's per-step record (firmware.csv: step, u, θ̂), kept in a
// buffer reserved before the loop: OnStep never allocates; rows beyond the
// reservation are counted and dropped, never grown into.
#pragma once

#include <cstdint>
#include <vector>

#include "firmware/app/control_task.hpp"

namespace hil::firmware {

struct StepRow {
  uint32_t step;
  double u_Nm;
  double theta_hat[4];
};

class StepRecorder final : public app::StepObserver {
 public:
  explicit StepRecorder(std::size_t capacity) { rows_.reserve(capacity); }

  void OnStep(uint32_t step, const control::ControlLawOutput& out) override {
    if (rows_.size() == rows_.capacity()) {
      ++dropped_;
      return;
    }
    rows_.push_back({step, out.u_Nm,
                     {out.theta_hat[0], out.theta_hat[1], out.theta_hat[2], out.theta_hat[3]}});
  }

  [[nodiscard]] const std::vector<StepRow>& rows() const { return rows_; }
  [[nodiscard]] uint64_t dropped() const { return dropped_; }

 private:
  std::vector<StepRow> rows_;
  uint64_t dropped_ = 0;
};

}  // namespace hil::firmware
