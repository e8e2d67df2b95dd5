// A standalone run of a co-simulation FMU (hil-fmu run, in the manner of the
// FMI standard's fmusim): fixed communication steps t_k = t0 + k·h up to the
// stop time, inputs from a CSV table, the chosen variables written to a CSV
// row at every communication point (t0 included). HOST-ONLY.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "common/error/error.hpp"
#include "hil_plant/fmu/fmu_instance.hpp"

namespace hil::fmu {

/// An input table: a first column `time` [s], strictly increasing, then one
/// column per input variable (header: the variable names; quotes allowed).
struct InputTable {
  std::string file;
  std::vector<std::string> names;
  std::vector<double> times_s;
  std::vector<std::vector<double>> columns;  // columns[j][row]

  /// Column j at time t: linear between rows for a continuous Real input,
  /// the last row at or before t otherwise (before the first row: the first).
  [[nodiscard]] double At(std::size_t j, double t_s, bool interpolate) const;
};

[[nodiscard]] host::Result<InputTable> ReadInputTable(const std::string& path);

struct RunSettings {
  double start_s = 0.0;
  double stop_s = 1.0;
  double step_s = 1e-3;
  std::vector<StartValue> starts;
  std::vector<std::string> outputs;  // empty: every output variable
};

/// Runs `fmu` (loaded, not yet initialized) and writes rows to `out` as it
/// goes (flushed every step, so a failure keeps every row before it).
/// Errors: an unknown or non-input input column, an unknown output, the
/// FMU's failure (the call, the time, its message).
[[nodiscard]] host::Status RunStandalone(FmuInstance& fmu, const RunSettings& settings,
                                         const InputTable* inputs, std::FILE* out);

}  // namespace hil::fmu
