#include "common/host/rt_setup.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstring>

namespace hil::host {

namespace {

// Touches `bytes` of stack below the caller so the pages are mapped (and,
// after mlockall(MCL_FUTURE), locked) before the loop needs them.
__attribute__((noinline)) void PrefaultStack(std::size_t bytes) {
  volatile unsigned char buf[256 * 1024];
  const std::size_t n = bytes < sizeof buf ? bytes : sizeof buf;
  for (std::size_t i = 0; i < n; i += 4096) buf[i] = 0;
}

}  // namespace

RtReport SetUpRealTime(int fifo_priority, std::size_t stack_bytes) {
  RtReport r;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    r.memory_locked = true;
  } else {
    r.notes += std::string("mlockall: ") + std::strerror(errno) + "; ";
  }
  sched_param sp{};
  sp.sched_priority = fifo_priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
    r.fifo = true;
    r.priority = fifo_priority;
  } else {
    r.notes += std::string("SCHED_FIFO: ") + std::strerror(errno) + "; ";
  }
  PrefaultStack(stack_bytes);
  r.stack_prefaulted_bytes = stack_bytes < 256 * 1024 ? stack_bytes : 256 * 1024;
  return r;
}

long PageFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt + u.ru_majflt;
}

}  // namespace hil::host
