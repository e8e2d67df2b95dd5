// Real-time setup for the Linux task (--rt): lock memory (mlockall), run at
// SCHED_FIFO, and pre-fault the stack so that the loop takes no page faults.
// Each step reports what it achieved; none is fatal (CI and containers may
// refuse some), the caller decides.
#pragma once

#include <string>

namespace hil::host {

struct RtReport {
  bool memory_locked = false;
  bool fifo = false;
  int priority = 0;
  std::size_t stack_prefaulted_bytes = 0;
  std::string notes;  // what failed and why (errno text)
};

[[nodiscard]] RtReport SetUpRealTime(int fifo_priority, std::size_t stack_bytes);

// Minor + major page faults of this process so far (getrusage).
[[nodiscard]] long PageFaults();

}  // namespace hil::host
