// What one run of the plant covers, from the scenario's [run] table and the
// command line: rate, duration, simulated command latency, log decimation,
// and the plant emulator's configuration. Shared by hil-sim and hil-plant.
#pragma once

#include <cmath>
#include <cstdint>

#include "common/config/scenario.hpp"
#include "hil_plant/emulator/plant_emulator.hpp"

namespace hil::plant {

struct SimOptions {
  double control_rate_hz = 1000.0;
  double command_latency_s = 0.0;
  double duration_s = 10.0;
  double log_rate_hz = 1000.0;
  PlantDynamics* dynamics = nullptr;  // [plant.fmu], opened by the caller (not owned); null: eq. (1)
};

[[nodiscard]] inline SimOptions OptionsFrom(const config::RunSettings& run) {
  return SimOptions{run.control_rate_hz, run.command_latency_s, run.duration_s, run.log_rate_hz,
                    nullptr};
}

// Command-line values that replace the scenario's [run] ones (0, or -1 for
// the latency: not given).
struct RunOverrides {
  double rate_hz = 0, duration_s = 0, latency_s = -1, log_rate_hz = 0;
};

// The scenario's [run] with the flags applied; `origin` then names each flag
// that set a value, so that config::CheckOverrides reports it as such (a flag
// is checked exactly as the scenario key it overrides). A log rate the user
// did not give follows a lower --rate down.
[[nodiscard]] inline config::RunSettings ApplyOverrides(config::RunSettings run,
                                                        const RunOverrides& o,
                                                        config::RunOrigin* origin) {
  using config::RunOrigin;
  if (o.rate_hz > 0) {
    run.control_rate_hz = o.rate_hz;
    origin->rate = RunOrigin::Flag("--rate", origin->rate);
    if (o.log_rate_hz <= 0 && run.log_rate_hz > run.control_rate_hz) {
      run.log_rate_hz = run.control_rate_hz;
    }
  }
  if (o.latency_s >= 0) {
    run.command_latency_s = o.latency_s;
    origin->latency = RunOrigin::Flag("--latency", origin->latency);
  }
  if (o.duration_s > 0) {
    run.duration_s = o.duration_s;
    origin->duration = RunOrigin::Flag("--duration", origin->duration);
  }
  if (o.log_rate_hz > 0) {
    run.log_rate_hz = o.log_rate_hz;
    origin->log_rate = RunOrigin::Flag("--log-rate", origin->log_rate);
  }
  return run;
}

[[nodiscard]] inline uint64_t PeriodCount(const SimOptions& o) {
  return static_cast<uint64_t>(std::llround(o.duration_s * o.control_rate_hz));
}

// Log every n-th period so that the log holds at most log_rate_hz rows per s.
[[nodiscard]] inline uint64_t LogStride(const SimOptions& o) {
  const double r = o.control_rate_hz / o.log_rate_hz;
  return r <= 1.0 ? 1 : static_cast<uint64_t>(std::llround(r));
}

// The emulator's configuration for a scenario; with `dynamics` (the
// scenario's [plant.fmu], opened), the run starts from its initial state.
[[nodiscard]] inline PlantEmulatorConfig PlantConfigFor(const config::Scenario& s,
                                                        double period_s,
                                                        PlantDynamics* dynamics = nullptr) {
  PlantEmulatorConfig c;
  c.params = s.plant.params;
  c.initial = dynamics ? dynamics->InitialState() : s.plant.initial;
  c.dynamics = dynamics;
  c.schedule = s.plant.schedule;
  c.period_s = period_s;
  c.max_substep_s = s.controller.run.max_substep_s;
  c.sensor = s.plant.sensor;
  c.supervision = s.plant.supervision;
  c.bus_faults = s.plant.bus_faults;
  c.max_counter_gap = static_cast<uint8_t>(s.controller.e2e.max_counter_gap);
  return c;
}

}  // namespace hil::plant
