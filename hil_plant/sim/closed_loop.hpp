// hil-sim's engine: the whole loop in one process, as the bench runs it over
// CAN. The firmware's own control task (app::ControlTask) and the plant's
// lockstep stepper (LockstepPlant) exchange real frames — protocol codec,
// CRC, E2E counters — over the in-memory bus. hil-plant and hil-firmware run
// the same two pieces over vcan0, and the MCU's SIL images run them on the
// target, so the lockstep bit-identity tests check the transport.
//
// A composition point (docs/architecture.md): the only host code under
// hil_plant/ that includes firmware/.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>

#include "common/bus/memory_bus.hpp"
#include "common/config/law_config.hpp"
#include "common/protocol/messages.hpp"
#include "firmware/app/control_task.hpp"
#include "hil_plant/emulator/lockstep_plant.hpp"
#include "hil_plant/run/run_log.hpp"
#include "hil_plant/emulator/run_metrics.hpp"
#include "hil_plant/run/run_plan.hpp"

namespace hil::plant {

// Keeps the estimates of the latest controller step, for the log.
class LatestStep final : public app::StepObserver {
 public:
  void OnStep(uint32_t /*step*/, const control::ControlLawOutput& out, bool /*safe*/) override {
    for (int j = 0; j < 4; ++j) theta_hat[j] = out.theta_hat[j];
  }
  double theta_hat[4] = {0, 0, 0, 0};
};

// Runs the scenario; fills `metrics` (every period) and `log` (every
// LogStride-th period; may be null). `progress(k, n)` is called about every
// 1 % of the run. False if the task failed to answer a State (never happens
// with a healthy task: it means the loop did not run what it reports), or if
// the plant's model (opt.dynamics, an FMU) failed.
template <typename S>
[[nodiscard]] bool RunClosedLoop(const config::Scenario& scenario, const SimOptions& opt,
                                 RunMetrics& metrics, LogSink* log,
                                 const std::function<void(uint64_t, uint64_t)>& progress = {}) {
  const double period_s = 1.0 / opt.control_rate_hz;
  const uint8_t node = static_cast<uint8_t>(scenario.controller.run.node_id);
  bus::MemoryBus<8> bus;  // a(): the firmware's end, b(): the plant's
  app::ControlTaskConfig task_config;
  task_config.law = config::LawConfigFor(scenario.controller, period_s);
  task_config.node_id = node;
  task_config.max_counter_gap = scenario.controller.e2e.max_counter_gap;
  app::ControlTask<S> task(task_config, bus.a());
  LatestStep latest;
  task.set_observer(&latest);
  LockstepPlant plant(PlantConfigFor(scenario, period_s, opt.dynamics), node,
                      opt.command_latency_s);

  const uint64_t n = PeriodCount(opt);
  const uint64_t stride = LogStride(opt);
  const uint64_t progress_every = n / 100 ? n / 100 : 1;
  if (log) log->Reserve(static_cast<std::size_t>(n / stride + 1));
  RunRecorder recorder(scenario.controller.reference, stride, metrics, log);

  protocol::CanFrame f{};
  (void)protocol::Encode(
      protocol::RunControlMsg{protocol::RunCommand::kStartLockstep,
                              static_cast<uint32_t>(std::llround(period_s * 1e9)), 0, 0},
      node, f);
  (void)bus.b().Send(f);
  task.Poll();
  uint64_t next_progress = 0;  // k of the next progress call (every progress_every)
  for (uint64_t k = 0; k < n; ++k) {
    // State k through the seeded fault stage (the same stage hil-plant runs).
    const StateOut out = plant.StateFrames();
    for (int c = 0; c < out.copies; ++c) (void)bus.b().Send(out.frame);
    if (out.has_late) (void)bus.b().Send(out.late);
    task.Poll();
    (void)task.ServiceLockstep();
    while (bus.b().Receive(f)) (void)plant.Offer(f);
    if (!plant.ready()) return false;
    const PeriodRecord rec = plant.Advance();
    if (plant.emulator().dynamics_failed()) return false;  // the FMU plant failed (its error())
    recorder.Record(rec, plant.command_Nm(), latest.theta_hat, std::nan(""));
    if (progress && k == next_progress) {
      progress(k, n);
      next_progress += progress_every;
    }
  }
  if (progress) progress(n, n);
  return true;
}

}  // namespace hil::plant
