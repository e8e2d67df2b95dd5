// A progress line on stderr for long runs ("PROGRAM: MODE  42.0 % (k / n
// periods)"), redrawn at most once a second. It reads the clock only every
// 1/1000 of the run, so that a loop calling it each period pays no system
// call per period (each clock read is one under User-Mode Linux).
#pragma once

#include <chrono>
#include <cinttypes>
#include <cstdint>
#include <cstdio>

namespace hil::host {

class ProgressLine {
 public:
  /// Nothing is shown when quiet, nor for runs that end within `min_s`.
  ProgressLine(const char* program, bool quiet, double min_s = 2.0)
      : program_(program), quiet_(quiet), min_s_(min_s), start_(Clock::now()), last_(start_) {}

  /// Period k of n done.
  void Show(uint64_t k, uint64_t n, const char* mode = "") {
    if (quiet_ || n == 0) return;
    const uint64_t stride = n / 1000 ? n / 1000 : 1;
    if (k < n && k % stride != 0) return;
    const Clock::time_point now = Clock::now();
    if (k < n && (Seconds(now - last_) < 1.0 || Seconds(now - start_) < min_s_)) return;
    if (k == n && !shown_) return;
    last_ = now;
    shown_ = true;
    std::fprintf(stderr, "\r%s: %s%s%5.1f %% (%" PRIu64 " / %" PRIu64 " periods)%s", program_,
                 mode, *mode ? " " : "", 100.0 * static_cast<double>(k) / static_cast<double>(n),
                 k, n, k == n ? "\n" : "");
  }

 private:
  using Clock = std::chrono::steady_clock;
  static double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

  const char* program_;
  bool quiet_;
  double min_s_;
  bool shown_ = false;
  Clock::time_point start_, last_;
};

}  // namespace hil::host
