// Writing a run directory (log.csv + metrics.json), in the one format shared
// by hil-sim and hil-plant. The design report in it is design_report.hpp's.
#pragma once

#include <string>
#include <vector>

#include "common/config/scenario.hpp"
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

// The files a run directory of hil-sim / hil-plant holds (ClearOutputs
// removes them, and their .part/.tmp, before a run).
inline const std::vector<std::string>& RunDirectoryFiles() {
  static const std::vector<std::string> files = {"log.csv", "metrics.json", "scenario.json"};
  return files;
}

// Writes scenario.json and metrics.json (tmp + rename) beside the log.csv streamed during the
// run, with a "timing" block if given; the error names the file.
[[nodiscard]] host::Status WriteRunDirectory(const std::string& dir, const config::Scenario& s,
                                             const RunDescription& run, const MetricsSummary& m,
                                             const LogCounts& log, const host::Json* timing);

// The scenario as it was loaded (every field of each table, defaults filled
// in, from the structs' field lists): the run directory's scenario.json.
[[nodiscard]] host::Json ScenarioJson(const config::Scenario& s);

// Why the run's tracking error is not a number it can report ("" when its
// RMS and final errors are finite): such a run did not do what its record
// says, and its program exits kRunFailed.
[[nodiscard]] std::string NonFiniteErrorReason(const MetricsSummary& m);

[[nodiscard]] std::string MetricsText(const MetricsSummary& m, double torque_limit_Nm);

}  // namespace hil::plant
