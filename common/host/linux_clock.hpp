// CLOCK_MONOTONIC for the Linux build of the task: read it and sleep until
// an absolute instant (clock_nanosleep, TIMER_ABSTIME, so wake times never
// drift with the time spent working).
#pragma once

#include <cerrno>
#include <cstdint>
#include <ctime>

namespace hil::host {

[[nodiscard]] inline int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

// Sleeps until the absolute CLOCK_MONOTONIC instant `t_ns`; restarts on EINTR.
inline void SleepUntilNs(int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(t_ns % 1000000000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// CLOCK_REALTIME − CLOCK_MONOTONIC now [ns]: shifts SO_TIMESTAMPNS receive
// stamps (CLOCK_REALTIME) onto the monotonic clock the loops run on. Read
// once before a loop (two clock reads, each a system call under UML).
[[nodiscard]] inline int64_t RealtimeMinusMonotonicNs() {
  timespec rt{};
  clock_gettime(CLOCK_REALTIME, &rt);
  const int64_t mono = MonotonicNs();
  return static_cast<int64_t>(rt.tv_sec) * 1000000000LL + rt.tv_nsec - mono;
}

}  // namespace hil::host
