// Evaluating a test case's checks on its run directory (log.csv, metrics.json,
// firmware.json; docs/hil_test.md says what each kind measures). The same
// code judges every mode: each reads the run's records, never the process
// that made them. Host-only.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/error/error.hpp"
#include "hil_plant/test_runner/test_file.hpp"

namespace hil::plant::test {

// The columns of a log.csv the checks read (one row per logged period).
struct Series {
  std::vector<double> t_s, x_rad, x_d_rad, x_err_rad, u_Nm, tau_Nm, delta, latency_s;
  std::vector<bool> safe;
  [[nodiscard]] std::size_t size() const { return t_s.size(); }
};

/// The log.csv at `path`; the error names the file and the column or row.
[[nodiscard]] host::Result<Series> ReadSeries(const std::string& path);

enum class Verdict { kPass, kFail, kError };
[[nodiscard]] const char* ToString(Verdict v);

struct Outcome {
  std::string name, kind, claim;
  std::optional<double> value;  // none when it could not be measured
  std::string value_text;       // the measured value with its unit
  std::string bound_text;       // "<= 0.8 s", ">= 1.1", "identical"
  Verdict verdict = Verdict::kError;
  std::string message;  // why it failed or could not be evaluated
};

// What a case's checks read: its run, and the runs it is compared with.
struct RunFiles {
  std::string run_dir;  // log.csv, metrics.json (firmware.json over a bus)
  std::string sim_dir;  // hil-sim's run of the same scenario (bit_identical), or ""
  std::vector<std::string> against_dirs;  // per check: the against run, or ""
  double torque_limit_Nm = 0;             // T
  double control_rate_hz = 0;
};

/// Every check of `c` on the run `files` (the case's run completed).
[[nodiscard]] std::vector<Outcome> Evaluate(const Case& c, const RunFiles& files);

/// Every check of `c` as an error with `why` (the run did not complete).
[[nodiscard]] std::vector<Outcome> AllErrors(const Case& c, const std::string& why);

}  // namespace hil::plant::test
