// The closed loop in one process: the firmware's control law and the plant
// emulator exchanging state and command through exactly the bus's
// quantization (protocol::Quantize, the same arithmetic as Encode + Decode).
// This is hil-sim's engine, and the reference the CAN lockstep run must
// reproduce bit for bit.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>

#include "common/config/law_config.hpp"
#include "common/protocol/messages.hpp"
#include "common/control/control_law.hpp"
#include "hil_plant/core/plant_emulator.hpp"
#include "hil_plant/core/run_plan.hpp"
#include "hil_plant/core/run_log.hpp"
#include "hil_plant/core/run_metrics.hpp"

namespace hil::plant {

// Fills `metrics` (every period) and `log` (every LogStride-th period; may be
// null). `progress(k, n)` is called about every 1 % of the run.
template <typename S>
void RunClosedLoop(const config::Scenario& scenario, const SimOptions& opt, RunMetrics& metrics,
                   RunLog* log, const std::function<void(uint64_t, uint64_t)>& progress = {}) {
  const double period_s = 1.0 / opt.control_rate_hz;
  PlantEmulator plant(PlantConfigFor(scenario, period_s));
  control::ControlLaw<S> law(config::LawConfigFor(scenario.controller, period_s));
  const model::ReferenceTrajectory<double>& reference = scenario.controller.reference;
  const uint64_t n = PeriodCount(opt);
  const uint64_t stride = LogStride(opt);
  const uint64_t progress_every = n / 100 ? n / 100 : 1;
  if (log) log->Reserve(static_cast<std::size_t>(n / stride + 1));

  for (uint64_t k = 0; k < n; ++k) {
    const model::PlantState sampled = plant.state();
    const double t_k = plant.time_s();
    const protocol::StateMsg meas =
        protocol::Quantize(protocol::StateMsg{sampled.position_rad, sampled.velocity_rad_s,
                                              static_cast<uint8_t>(k & 0x0F)});
    const control::ControlLawOutput out =
        law.Compute(static_cast<uint32_t>(k), meas.position_rad, meas.velocity_rad_s);
    const double u = protocol::Quantize(protocol::CommandMsg{out.u_Nm, 0, 0, 0}).u_Nm;
    (void)plant.ScheduleCommand(u, t_k + opt.command_latency_s);
    const PeriodRecord rec = plant.AdvancePeriod();

    const control::ReferenceSample<double> ref = reference.At(t_k);
    metrics.Add(t_k, sampled.position_rad - ref.position_rad, u, rec.tau_Nm, rec.delta,
                rec.saturated);
    if (log && k % stride == 0) {
      log->Push(LogRow{t_k, sampled.position_rad, ref.position_rad, sampled.velocity_rad_s,
                       ref.velocity_rad_s, u, rec.tau_Nm, rec.delta,
                       {out.theta_hat[0], out.theta_hat[1], out.theta_hat[2], out.theta_hat[3]},
                       std::nan("")});
    }
    if (progress && k % progress_every == 0) progress(k, n);
  }
  if (progress) progress(n, n);
}

}  // namespace hil::plant
