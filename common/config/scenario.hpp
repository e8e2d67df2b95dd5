// Scenario files (TOML): [plant], [controller], [reference], [fault], [run],
// and the optional [supervision] (the plant's command timeout), [fault.bus]
// and [fault.sensor] (seeded link and sensor faults), [e2e] (both ends).
//
// Two loaders, so that the firmware can never see the plant's true values:
//   LoadControllerSide(path): [controller], [reference], [run] only. [plant]
//     and [fault] are not even read (their contents are not validated here).
//   LoadScenario(path): everything (plant emulator, hil-sim, design checker).
// Every value is validated when loaded; an error names the file, the key and
// the reason. Host-only (std::string, toml++); nothing here runs in the task.
#pragma once

#include <optional>
#include <string>

#include "common/control/pd_controller.hpp"
#include "common/control/spsd_controller.hpp"
#include "common/control/types.hpp"
#include "common/control/z00_controller.hpp"
#include "common/model/actuator_model.hpp"
#include "common/model/fault_schedule.hpp"
#include "common/model/link_faults.hpp"
#include "common/model/reference.hpp"

namespace hil::config {

struct ConfigError {
  std::string file;
  std::string key;     // dotted path, e.g. "controller.spsd.k1"; empty for syntax errors
  std::string reason;
  [[nodiscard]] std::string Message() const;  // "FILE: KEY: REASON"
};

struct RunSettings {
  double duration_s = 0.0;
  double control_rate_hz = 1000.0;     // firmware task rate
  double command_latency_s = 0.0;      // hil-sim: command applied this long after sampling
  double max_substep_s = 2.5e-4;       // plant RK4 step bound
  double log_rate_hz = 1000.0;         // log.csv decimation (metrics use every period)
  int node_id = 0;                     // CAN node id (0..15); the DBC describes node 0
  [[nodiscard]] double period_s() const { return 1.0 / control_rate_hz; }
};

// [e2e] (both ends read it): the receive state machine's tolerated counter step.
struct E2eSettings {
  int max_counter_gap = 2;  // largest accepted counter step, 1..3 (2: one lost frame)
};

struct ControllerSide {
  std::string name;                    // scenario name (file stem unless [scenario].name)
  control::ControllerKind kind = control::ControllerKind::kSpsd;
  control::SpsdConfig<double> spsd{};
  control::Z00Config<double> z00{};
  control::PdConfig<double> pd{};
  model::ReferenceTrajectory<double> reference{};
  RunSettings run{};
  // [controller] latency_compensation / latency_compensation_s (default off).
  control::LatencyCompensation compensation = control::LatencyCompensation::kOff;
  double compensation_latency_s = 0.0;  // L [s]
  E2eSettings e2e{};
};

struct PlantSide {
  model::PlantParams params{};
  model::PlantState initial{};
  model::FaultSchedule schedule = model::FaultSchedule::Healthy();
  model::BusFaultConfig bus_faults{};      // [fault.bus]
  model::SensorFaultConfig sensor{};       // [fault.sensor]
  model::SupervisionConfig supervision{};  // [supervision]
};

struct Scenario {
  std::string file;
  ControllerSide controller;
  PlantSide plant;
};

template <typename T>
struct Loaded {
  std::optional<T> value;
  ConfigError error;
  explicit operator bool() const { return value.has_value(); }
};

[[nodiscard]] Loaded<Scenario> LoadScenario(const std::string& path);
[[nodiscard]] Loaded<ControllerSide> LoadControllerSide(const std::string& path);

}  // namespace hil::config
