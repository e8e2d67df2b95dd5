// Timing of the periodic task, measured inside it without allocation:
// wake-up latency (actual minus planned wake time), compute time, period
// (time between consecutive wakes) and deadline overruns, each into a
// fixed-bin histogram with p50/p99/p99.9/max.
//
// Overrun policy (PeriodScheduler): when a period's work ends after the next
// planned wake, the missed wake-ups are skipped — the schedule jumps to the
// first planned instant still in the future, there is no catch-up burst — and
// each skipped period is counted. After kSafeStateAfterOverruns consecutive
// overrunning periods the platform puts the task in its safe state.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace hil::app {

// Consecutive overrunning periods before the safe state. 3: one late period
// is noise on a shared host, two can be a burst; three in a row at 1 kHz
// means the controller has been blind for > 3 ms, beyond which the examples'
// sampled-data margins (paper-notes.md, ~0.7 ms of extra lag) are gone.
inline constexpr uint32_t kSafeStateAfterOverruns = 3;

// Histogram of durations [ns] with kBins bins of kBinNs each; the last bin
// also counts everything above. Exact max and count kept aside.
template <std::size_t kBins, uint32_t kBinNs>
class DurationHistogram {
 public:
  void Add(int64_t ns) {
    if (ns < 0) ns = 0;
    const uint64_t u = static_cast<uint64_t>(ns);
    const uint64_t bin = u / kBinNs;
    ++bins_[bin < kBins ? bin : kBins - 1];
    ++count_;
    if (u > max_) max_ = u;
    sum_ += u;
  }

  // Upper edge [ns] of the bin holding quantile q (0..1); 0 with no samples.
  [[nodiscard]] uint64_t Quantile(double q) const {
    if (count_ == 0) return 0;
    const uint64_t rank = static_cast<uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
    uint64_t seen = 0;
    for (std::size_t i = 0; i < kBins; ++i) {
      seen += bins_[i];
      if (seen >= rank) {
        const uint64_t edge = static_cast<uint64_t>(i + 1) * kBinNs;
        return edge < max_ ? edge : max_;
      }
    }
    return max_;
  }

  [[nodiscard]] uint64_t count() const { return count_; }
  [[nodiscard]] uint64_t max() const { return max_; }
  [[nodiscard]] double mean() const {
    return count_ ? static_cast<double>(sum_) / static_cast<double>(count_) : 0.0;
  }
  [[nodiscard]] uint64_t bin(std::size_t i) const { return bins_[i]; }
  static constexpr std::size_t bins() { return kBins; }
  static constexpr uint32_t bin_ns() { return kBinNs; }

 private:
  std::array<uint32_t, kBins> bins_{};
  uint64_t count_ = 0;
  uint64_t max_ = 0;
  uint64_t sum_ = 0;
};

// Plans absolute wake times on a fixed grid t0 + k·T and applies the skip
// policy. Pure arithmetic on [ns]: the platform reads the clock and sleeps.
class PeriodScheduler {
 public:
  PeriodScheduler(int64_t start_ns, int64_t period_ns)
      : period_ns_(period_ns), next_wake_ns_(start_ns + period_ns) {}

  [[nodiscard]] int64_t next_wake_ns() const { return next_wake_ns_; }
  [[nodiscard]] int64_t period_ns() const { return period_ns_; }

  // Call when the period's work is done, at `now_ns`. Returns the number of
  // planned wake-ups that were missed (0 normally) and advances the plan to
  // the first one still in the future.
  uint32_t Finish(int64_t now_ns) {
    next_wake_ns_ += period_ns_;
    uint32_t skipped = 0;
    if (now_ns >= next_wake_ns_) {
      const int64_t behind = now_ns - next_wake_ns_;
      const int64_t n = behind / period_ns_ + 1;
      next_wake_ns_ += n * period_ns_;
      skipped = static_cast<uint32_t>(n);
    }
    total_skipped_ += skipped;
    consecutive_overruns_ = skipped ? consecutive_overruns_ + 1 : 0;
    if (skipped) ++overrun_periods_;
    return skipped;
  }

  [[nodiscard]] uint64_t total_skipped() const { return total_skipped_; }
  [[nodiscard]] uint64_t overrun_periods() const { return overrun_periods_; }
  [[nodiscard]] uint32_t consecutive_overruns() const { return consecutive_overruns_; }
  [[nodiscard]] bool safe_state_due() const {
    return consecutive_overruns_ >= kSafeStateAfterOverruns;
  }

 private:
  int64_t period_ns_;
  int64_t next_wake_ns_;
  uint64_t total_skipped_ = 0;
  uint64_t overrun_periods_ = 0;
  uint32_t consecutive_overruns_ = 0;
};

// Everything the task measures per period. Host: 1 µs bins up to 20 ms.
template <std::size_t kBins = 20000, uint32_t kBinNs = 1000>
struct LoopTiming {
  DurationHistogram<kBins, kBinNs> wake_latency;  // actual − planned wake
  DurationHistogram<kBins, kBinNs> compute;       // wake → work done
  DurationHistogram<kBins, kBinNs> period;        // wake → next wake
  int64_t last_wake_ns = -1;
  uint64_t periods = 0;

  // Returns the period length since the previous wake (or −1 for the first).
  int64_t Record(int64_t planned_ns, int64_t woke_ns, int64_t done_ns) {
    wake_latency.Add(woke_ns - planned_ns);
    compute.Add(done_ns - woke_ns);
    int64_t p = -1;
    if (last_wake_ns >= 0) {
      p = woke_ns - last_wake_ns;
      period.Add(p);
    }
    last_wake_ns = woke_ns;
    ++periods;
    return p;
  }
};

}  // namespace hil::app
