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

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/config/config_error.hpp"
#include "common/config/reference_csv.hpp"
#include "common/control/pd_controller.hpp"
#include "common/control/spsd_controller.hpp"
#include "common/control/types.hpp"
#include "common/control/z00_controller.hpp"
#include "common/model/actuator_model.hpp"
#include "common/model/fault_schedule.hpp"
#include "common/model/fields.hpp"
#include "common/model/link_faults.hpp"
#include "common/model/reference.hpp"

namespace hil::config {

// Limits of [run] (and of every command-line flag that overrides a [run]
// value: the programs apply the flag, then call CheckRun, so a flag can never
// reach a value the scenario file could not).
inline constexpr double kMinRunPeriods = 10;          // a run covers at least this many periods
inline constexpr double kMaxRunPeriods = 5e6;         // what the record holds (~1.4 h at 1 kHz)
inline constexpr double kMaxCommandLatencyS = 0.1;    // [s]
inline constexpr double kMaxSubstepsPerPeriod = 1e4;  // RK4 substeps per control period
inline constexpr double kMaxSubstepS = 1.0;           // [s]
inline constexpr double kMaxRk4StepStiffness = 2.5;   // h·λ bound (RK4 is stable to ~2.78)

struct RunSettings {
  double duration_s = 0.0;
  double control_rate_hz = 1000.0;     // firmware task rate
  double command_latency_s = 0.0;      // hil-sim: command applied this long after sampling
  double max_substep_s = 2.5e-4;       // plant RK4 step bound
  double log_rate_hz = 1000.0;         // log.csv decimation (metrics use every period)
  int node_id = 0;                     // CAN node id (0..15); the DBC describes node 0
  [[nodiscard]] double period_s() const { return 1.0 / control_rate_hz; }

  // [run]; the limits between fields are CheckRun's.
  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Optional;
    using fields::Range;
    v(fields::Required("duration_s", "s", Range::Positive(), "length of the run"), s.duration_s...);
    v(fields::Required("control_rate_hz", "Hz", Range::Positive(), "the firmware task's rate"),
      s.control_rate_hz...);
    v(Optional("command_latency_s", "s", Range::Closed(0.0, kMaxCommandLatencyS),
               "hil-sim: command applied this long after sampling"),
      s.command_latency_s...);
    v(Optional("max_substep_s", "s", Range::Positive(), "the plant's RK4 step bound"),
      s.max_substep_s...);
    v(Optional("log_rate_hz", "Hz", Range::Positive(), "log.csv rows per second")
          .DefaultText("min(1000, control_rate_hz)"),
      s.log_rate_hz...);
    v(Optional("node_id", "", Range::Closed(0.0, 15.0), "CAN node id").Integer(), s.node_id...);
  }
};

// [e2e] (both ends read it): the receive state machine's tolerated counter step.
struct E2eSettings {
  int max_counter_gap = 2;  // largest accepted counter step, 1..3 (2: one lost frame)

  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    v(fields::Optional("max_counter_gap", "", fields::Range::Closed(1.0, 3.0),
                       "largest accepted counter step (2: one lost frame)")
          .Integer(),
      s.max_counter_gap...);
  }
};

// The law's members have ControlLawConfig's names (config::LawConfigFor
// copies them by its field list).
struct ControllerSide {
  std::string name;                    // scenario name (file stem unless [scenario].name)
  control::ControllerKind kind = control::ControllerKind::kSpsd;
  control::SpsdConfig<double> spsd{};
  control::Z00Config<double> z00{};
  control::PdConfig<double> pd{};
  model::ReferenceTrajectory<double> reference{};
  // shape = "table": the rows reference.table points into (shared by copies,
  // so a copy of the scenario keeps them alive); null for the other shapes.
  std::shared_ptr<const ReferenceTableData> reference_table;
  RunSettings run{};
  // [controller] latency_compensation / latency_compensation_s (default off).
  control::LatencyCompensation compensation = control::LatencyCompensation::kOff;
  double compensation_latency_s = 0.0;  // L [s]
  E2eSettings e2e{};
};

// [plant.fmu]: an FMI 2.0 co-simulation FMU integrates the plant in place of
// eq. (1) (hil_plant/fmu). The bench still applies Δ(t), the saturation at T
// of [plant], the link and sensor faults and the supervision outside it: the
// torque input receives τ, the two outputs are read back after every
// integration segment. [plant]'s parameters remain the nominal model the
// design check reads.
struct FmuPlantSpec {
  std::string path;                           // absolute; the key is relative to the scenario
  std::string torque_input = "u_Nm";          // input variable that receives τ [N·m]
  std::string position_output = "x_rad";      // output variable: x [rad]
  std::string velocity_output = "v_rad_s";    // output variable: ẋ [rad/s]
  std::vector<std::pair<std::string, double>> parameters;  // [plant.fmu.parameters]
  // plant_parameters = true: every [plant] key (and x0_rad, v0_rad_s,
  // max_substep_s from the initial state and [run]) is also set as the FMU
  // parameter of that name, before `parameters` (an FMU the bench exported).
  bool plant_parameters = false;
  [[nodiscard]] bool enabled() const { return !path.empty(); }
};

struct PlantSide {
  FmuPlantSpec fmu;                        // [plant.fmu]; disabled: eq. (1)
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

// Where each [run] value came from: its scenario key, or the flag that
// overrode it (named in the error, e.g. "--rate (overrides run.control_rate_hz)").
struct RunOrigin {
  std::string duration = "run.duration_s";
  std::string rate = "run.control_rate_hz";
  std::string latency = "run.command_latency_s";
  std::string max_substep = "run.max_substep_s";
  std::string log_rate = "run.log_rate_hz";
  /// The name of a value that `flag` set instead of the scenario's `key`.
  static std::string Flag(const std::string& flag, const std::string& key) {
    return flag + " (overrides " + key + ")";
  }
};

/// The ranges and cross-rules of [run]: duration covers at least
/// kMinRunPeriods and at most kMaxRunPeriods periods, period in [1 us, 50 ms],
/// latency <= 0.1 s, max substep in [period / 1e4, 1 s], log rate <= control
/// rate. The first broken rule, or nothing.
[[nodiscard]] std::optional<ConfigError> CheckRun(const RunSettings& run, const std::string& file,
                                                  const RunOrigin& origin = {});

/// The plant's integration is meaningful at this run's step: the RK4 substep
/// h = min(max_substep, period) times the plant's fastest rate
/// λ = (f_v + f_c β) / m + sqrt(α g'max / m) stays within kMaxRk4StepStiffness
/// (otherwise the emulator diverges to NaN).
[[nodiscard]] std::optional<ConfigError> CheckIntegration(const model::PlantParams& p,
                                                          const RunSettings& run,
                                                          const std::string& file,
                                                          const RunOrigin& origin = {});

/// `run` (the scenario's [run] with command-line overrides applied, named in
/// `origin`) checked as the loader checks the file: CheckRun, then
/// CheckIntegration with the scenario's plant.
[[nodiscard]] std::optional<ConfigError> CheckOverrides(const Scenario& s, const RunSettings& run,
                                                        const RunOrigin& origin);

[[nodiscard]] Loaded<Scenario> LoadScenario(const std::string& path);
[[nodiscard]] Loaded<ControllerSide> LoadControllerSide(const std::string& path);

/// The same loaders on a file's bytes already in memory (`name`: the file
/// name errors carry and the scenario name's default). tests/fuzz feeds them
/// arbitrary bytes: a value or an error, never a crash, an abort or a hang.
[[nodiscard]] Loaded<Scenario> LoadScenarioText(const std::string& text, const std::string& name);
[[nodiscard]] Loaded<ControllerSide> LoadControllerSideText(const std::string& text,
                                                            const std::string& name);

}  // namespace hil::config
