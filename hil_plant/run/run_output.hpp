// Writing a run directory (log.csv, metrics.json, scenario.json) and the design report, in
// the one format shared by hil-sim and hil-plant.
#pragma once

#include <string>
#include <vector>

#include "common/config/scenario.hpp"
#include "common/design/design_check.hpp"
#include "hil_plant/run/run_log.hpp"
#include "hil_plant/emulator/run_metrics.hpp"

namespace hil::plant {

struct RunDescription {
  std::string mode;            // "sim", "lockstep", "realtime"
  std::string scalar;          // controller scalar type: "double", "float", "fixed"
  double control_rate_hz = 0;
  double command_latency_s = 0;
  double duration_s = 0;
  std::string status = "completed";  // or what ended the run ("interrupted", ...)
};

// The design checker's inputs for a scenario at a rate and latency (every
// controller kind: SP-SD gets Proposition 1's conditions, Z00 and PD their
// actuator bound and the sampling check).
[[nodiscard]] control::DesignInputs DesignInputsFor(const config::Scenario& s,
                                                    double control_rate_hz, double latency_s);

[[nodiscard]] host::Json DesignJson(const control::DesignReport& r);
// Human-readable report (several lines), for hil-sim's --check and summary:
// every assumption checked, what a failure does to the guarantee, units on
// every figure. DesignJson holds the same for --check --json and metrics.json.
[[nodiscard]] std::string DesignText(const control::DesignReport& r);

// The files a run directory of hil-sim / hil-plant holds (ClearOutputs
// removes them, and their .part/.tmp, before a run).
inline const std::vector<std::string>& RunDirectoryFiles() {
  static const std::vector<std::string> files = {"log.csv", "metrics.json", "scenario.json"};
  return files;
}

// The scenario as it was loaded (every field of each table, defaults filled
// in, from the structs' field lists): the run directory's scenario.json.
[[nodiscard]] host::Json ScenarioJson(const config::Scenario& s);

// Writes scenario.json and metrics.json (tmp + rename) beside the log.csv
// streamed during the run, with a "timing" block if given. False + reason on
// error.
[[nodiscard]] bool WriteRunDirectory(const std::string& dir, const config::Scenario& s,
                                     const RunDescription& run, const MetricsSummary& m,
                                     const LogCounts& log, const host::Json* timing,
                                     std::string* error);

// Why the run's tracking error is not a number it can report ("" when its
// RMS and final errors are finite): such a run did not do what its record
// says, and its program exits kRunFailed.
[[nodiscard]] std::string NonFiniteErrorReason(const MetricsSummary& m);

[[nodiscard]] std::string MetricsText(const MetricsSummary& m, double torque_limit_Nm);

}  // namespace hil::plant
