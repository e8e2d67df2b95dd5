// hil-firmware's settings (its command line) and what a run loop reports:
// the types every stage of the process (firmware_process.hpp), its loops
// (firmware_loops.hpp) and its records (firmware_records.hpp) share.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/host/cli.hpp"
#include "common/host/exit_codes.hpp"
#include "common/host/scalar_kind.hpp"

namespace hil::firmware {

using host::ExitCode;

// While waiting (for the start, or for frames in lockstep) the process
// wakes this often [ns]; silence is counted in such waits, so the lockstep
// loop reads no clock.
inline constexpr int64_t kWaitSliceNs = 100'000'000;
inline constexpr double kWaitSliceS = 1e-9 * static_cast<double>(kWaitSliceNs);
// Kernel receive buffer [bytes]: a VM stall must not overflow it.
inline constexpr int kReceiveBufferBytes = 1 << 20;
// Stack prefaulted and locked with --rt [bytes].
inline constexpr std::size_t kRtStackBytes = 256 * 1024;
// Records reserved beyond the scenario's periods (VM stalls, re-sends).
inline constexpr double kRecordMargin = 1.05;
inline constexpr std::size_t kRecordSlack = 1024;
// firmware.csv's queue to its writer thread: a second of steps (at least
// 4096, at most 2^18 rows) rides out a stalled writer.
inline constexpr double kRecordQueueS = 1.0;
// Event-triggered: one period in this many reads the clock after its send.
inline constexpr uint64_t kClockSampleEvery = 16;

// What starts a real-time period: the State's arrival (event-triggered, the
// default on Linux: the firmware blocks on the bus and answers each fresh
// State at once) or the firmware's own timer (an MCU sampling its sensors).
enum class Trigger { kState, kTimer };

struct FirmwareOptions {
  std::string scenario, out;
  host::BusNodeFlags bus;
  host::ScalarKind scalar = host::ScalarKind::kDouble;
  double rate_hz = 0;  // 0: the scenario's
  // Real time: first wake this long after the plant's start frame arrives.
  // The plant sends State k at its tick k; waking a little later lets State k
  // arrive first, so the command answers the newest sample [s].
  double phase_s = 250e-6;
  // Enter the safe state after k consecutive overruns (loop_timing.hpp). A
  // bench on a host that cannot keep the period (User-Mode Linux) may turn it
  // off to study the controller under jitter instead.
  bool overrun_safe_state = true;
  Trigger trigger = Trigger::kState;
  // Real time: a run with more than this share of its periods in the safe
  // state did not run the controller it reports: it exits 5 (kRunFailed).
  double max_safe_share = 0.25;
  // Real time: a command delay after the bus that the loop cannot measure (a drive's dead
  // time; hil-plant --latency holds each Command this long): latency compensation, when
  // the scenario turns it on, adds it to its L. No effect with compensation off [s].
  double extra_latency_s = 0.0;
};

// What the loop did, for the summary and the records.
struct LoopReport {
  ExitCode status = ExitCode::kOk;
  uint64_t periods = 0;
  uint64_t overrun_periods = 0, skipped_periods = 0, safe_state_entries = 0;
  uint32_t longest_streak = 0;
  int64_t first_wake_ns = 0, next_wake_ns = 0, last_done_ns = 0;
  uint64_t allocations = 0;         // heap allocations inside the loop
  long page_faults = 0;             // page faults inside the loop
  uint64_t stale_waits = 0;         // event-triggered: waits of 1.5 T that ended without a State
  int64_t latency_estimate_ns = 0;  // event-triggered: the last L the compensation used
  uint64_t clock_samples = 0;       // event-triggered: periods whose State -> Command was timed
  uint64_t late_in_samples = 0;     // ... of which answered after the next State was due
  uint64_t system_calls = 0;        // on the socket, inside the loop
};

// One row of timing.csv (real time only).
struct PeriodTrace {
  uint64_t period;
  int64_t wake_latency_ns, compute_ns, period_ns;
  uint32_t skipped;
  bool safe;  // event-triggered: the task was in its safe state after this period
};

}  // namespace hil::firmware
