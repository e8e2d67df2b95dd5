// Running test cases (hil-test): each case's resolved scenario written to its
// case directory, its run (sim: hil-sim, cases in parallel; lockstep and
// realtime: tools/run-hil, every case in one tools/vcan exec session), the
// checks evaluated on the run directory, and for a failed case a bundle that
// reproduces it (the resolved scenario with every seed, the test file, the
// bus record, the exact commands, the build id). Host-only.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "hil_plant/test_runner/report.hpp"
#include "hil_plant/test_runner/test_file.hpp"

namespace hil::plant::test {

struct RunnerOptions {
  Mode mode = Mode::kSim;
  std::string out;        // the suite's directory (one subdirectory per case)
  unsigned jobs = 1;      // cases (and figures) at once on this host
  bool plot = true;       // figures with tools/plot
  std::string bin_dir;    // hil-sim (and, for run-hil, hil-plant + hil-firmware)
  std::string tools_dir;  // tools/run-hil, tools/vcan, tools/plot
  std::string build_id;   // git describe of the tree the binaries came from
  std::string command;    // hil-test's own command line (the bundle's)
  double vcan_timeout_s = 3600;
};

/// Runs `cases` in `o.mode` (a case that does not name the mode is skipped)
/// and returns one result per case, in order.
[[nodiscard]] std::vector<CaseResult> RunCases(const std::vector<Case>& cases,
                                               const RunnerOptions& o);

/// Runs `argv` with stdout and stderr to `log_path`; its exit code (127: it
/// could not be started, 128 + N: killed by signal N).
[[nodiscard]] int Spawn(const std::vector<std::string>& argv, const std::string& log_path);

/// Calls fn(0..n-1) on `jobs` threads.
void ParallelFor(std::size_t n, unsigned jobs, const std::function<void(std::size_t)>& fn);

/// `s` quoted for bash (single quotes).
[[nodiscard]] std::string ShellQuote(const std::string& s);

}  // namespace hil::plant::test
