// SIGINT/SIGTERM for the bus processes (hil-firmware, hil-plant): the loop
// ends at its next period, the records are written complete, and the exit
// code is 130 (ExitCode::kInterrupted). The handler only sets a flag; the
// loops read it once per period (a load, no system call).
#pragma once

#include <csignal>

namespace hil::host {

// Set by the handler; read through StopSignalled().
extern volatile std::sig_atomic_t g_stop_signal;

/// Installs the handler for SIGINT and SIGTERM.
void InstallStopSignal();

/// A stop signal arrived since InstallStopSignal().
[[nodiscard]] inline bool StopSignalled() { return g_stop_signal != 0; }

}  // namespace hil::host
