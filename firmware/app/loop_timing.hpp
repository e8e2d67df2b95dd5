// Timing of the periodic task, measured inside it without allocation:
// wake-up latency (actual minus planned wake time), compute time, period
// (time between consecutive wakes), period jitter |period − T|, deadline
// overruns and the firmware → plant → firmware round trip over the bus, each
// into a fixed-bin histogram with p50/p99/p99.9/max.
//
// Overrun policy (PeriodScheduler): the plan is the fixed grid w0 + k·T
// (w0 = first planned wake). A period overruns when its work ends at or after
// the next planned wake. The missed wake-ups are then skipped — the schedule
// jumps to the first grid instant still in the future, there is no catch-up
// burst — and each skipped wake is counted (total_skipped). A late *wake*
// (the OS woke us after the next grid instant) is an overrun the same way.
// Invariant after every Finish(): next_wake = w0 + (finished + skipped)·T,
// exactly, and next_wake − T ≤ now < next_wake: no drift, ever.
//
// Safe state: after kSafeStateAfterOverruns (k = 3) consecutive overrunning
// periods safe_state_due() is true and the platform puts the task in its safe
// state (u = 0); one on-time period resets the streak (2 overruns + 1 good
// period + 1 overrun never triggers it).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "common/protocol/e2e.hpp"

namespace hil::app {

// Consecutive overrunning periods before the safe state. 3: one late period
// is noise on a shared host, two can be a burst; three in a row at 1 kHz
// means the controller has been blind for > 3 ms, beyond which the examples'
// sampled-data margins (docs/paper_notes.md, ~0.7 ms of extra lag) are gone.
inline constexpr uint32_t kSafeStateAfterOverruns = 3;

// Histogram of durations [ns] with kBins bins of kBinNs each; the last bin
// also counts everything above (overflow). Exact max, sum and count kept aside.
template <std::size_t kBins, uint32_t kBinNs>
class DurationHistogram {
  static_assert(kBins >= 2 && kBinNs >= 1, "at least two bins of at least 1 ns");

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

  // Quantile q (0..1) [ns]: the sample of rank floor(q·(n−1)) (0-based, in
  // sorted order) rounded up to the upper edge of its bin, never above the
  // exact max; in the overflow bin, the exact max. 0 with no samples. So it
  // is ≥ the exact order statistic and < it + kBinNs (below the overflow).
  [[nodiscard]] uint64_t Quantile(double q) const {
    if (count_ == 0) return 0;
    if (q < 0) q = 0;
    if (q > 1) q = 1;
    const uint64_t rank = static_cast<uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
    uint64_t seen = 0;
    for (std::size_t i = 0; i + 1 < kBins; ++i) {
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
  [[nodiscard]] uint64_t overflow() const { return bins_[kBins - 1]; }
  static constexpr std::size_t bins() { return kBins; }
  static constexpr uint32_t bin_ns() { return kBinNs; }

 private:
  std::array<uint32_t, kBins> bins_{};
  uint64_t count_ = 0;
  uint64_t max_ = 0;
  uint64_t sum_ = 0;
};

// Plans absolute wake times on a fixed grid w0 + k·T and applies the skip
// policy. Pure integer arithmetic on [ns]: the platform reads the clock and
// sleeps, so tests drive it with a fake clock.
class PeriodScheduler {
 public:
  // First planned wake at start_ns + period_ns.
  PeriodScheduler(int64_t start_ns, int64_t period_ns)
      : period_ns_(period_ns),
        first_wake_ns_(start_ns + period_ns),
        next_wake_ns_(start_ns + period_ns) {}

  [[nodiscard]] int64_t next_wake_ns() const { return next_wake_ns_; }
  [[nodiscard]] int64_t first_wake_ns() const { return first_wake_ns_; }
  [[nodiscard]] int64_t period_ns() const { return period_ns_; }

  // Call when the period's work is done, at `now_ns`. Returns the number of
  // planned wake-ups that were missed (0 normally) and advances the plan to
  // the first one still in the future.
  uint32_t Finish(int64_t now_ns) {
    ++finished_;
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
    if (consecutive_overruns_ > longest_overrun_streak_) {
      longest_overrun_streak_ = consecutive_overruns_;
    }
    if (skipped) ++overrun_periods_;
    return skipped;
  }

  // Periods run (Finish calls); with total_skipped() they account for every
  // grid slot: next_wake = first_wake + (finished + skipped)·T.
  [[nodiscard]] uint64_t finished() const { return finished_; }
  [[nodiscard]] uint64_t total_skipped() const { return total_skipped_; }
  [[nodiscard]] uint64_t overrun_periods() const { return overrun_periods_; }
  [[nodiscard]] uint32_t consecutive_overruns() const { return consecutive_overruns_; }
  [[nodiscard]] uint32_t longest_overrun_streak() const { return longest_overrun_streak_; }
  [[nodiscard]] bool safe_state_due() const {
    return consecutive_overruns_ >= kSafeStateAfterOverruns;
  }

 private:
  int64_t period_ns_;
  int64_t first_wake_ns_;
  int64_t next_wake_ns_;
  uint64_t finished_ = 0;
  uint64_t total_skipped_ = 0;
  uint64_t overrun_periods_ = 0;
  uint32_t consecutive_overruns_ = 0;
  uint32_t longest_overrun_streak_ = 0;
};

// Firmware → plant → firmware round trip: from the first send of the Command
// answering State c to the arrival of State c+1 (4-bit rolling counters), the
// first State the plant can have computed with that Command. A Command re-sent
// for the same State (stale periods) keeps the first send time; a State with
// another counter (c+1 lost) drops the pending measurement.
class RoundTripMeter {
 public:
  void OnCommandSent(uint8_t echo_counter, int64_t sent_ns) {
    const uint8_t want = protocol::NextCounter(echo_counter);
    if (pending_ && want == want_counter_) return;  // repeat for the same State
    pending_ = true;
    want_counter_ = want;
    sent_ns_ = sent_ns;
  }

  // Returns the round trip [ns], or −1 if this State closes no measurement.
  int64_t OnStateReceived(uint8_t counter, int64_t received_ns) {
    if (!pending_) return -1;
    pending_ = false;
    if (protocol::CounterOf(counter) != want_counter_) {
      ++unmatched_;
      return -1;
    }
    return received_ns - sent_ns_;
  }

  [[nodiscard]] uint64_t unmatched() const { return unmatched_; }

 private:
  bool pending_ = false;
  uint8_t want_counter_ = 0;
  int64_t sent_ns_ = 0;
  uint64_t unmatched_ = 0;
};

// Running median of a stream of durations [ns] without storing it: each
// sample moves the estimate one step towards itself (stochastic
// approximation; it settles where half the samples lie on each side). The
// event-triggered firmware tracks its State → Command time with it for the
// measured latency compensation. Integer only, MCU-safe.
class RunningMedian {
 public:
  explicit RunningMedian(int64_t initial_ns = 0, int64_t step_ns = 1000)
      : median_ns_(initial_ns), step_ns_(step_ns) {}
  void Add(int64_t ns) {
    if (ns > median_ns_) {
      median_ns_ += step_ns_ < ns - median_ns_ ? step_ns_ : ns - median_ns_;
    } else if (ns < median_ns_) {
      median_ns_ -= step_ns_ < median_ns_ - ns ? step_ns_ : median_ns_ - ns;
    }
  }
  [[nodiscard]] int64_t median_ns() const { return median_ns_; }

 private:
  int64_t median_ns_;
  int64_t step_ns_;
};

// Everything the task measures per period. Host: 1 µs bins up to 20 ms.
template <std::size_t kBins = 20000, uint32_t kBinNs = 1000>
struct LoopTiming {
  using Histogram = DurationHistogram<kBins, kBinNs>;
  Histogram wake_latency;  // actual − planned wake
  Histogram compute;       // wake → work done
  Histogram period;        // wake → next wake
  Histogram jitter;        // |period − period_target_ns|
  Histogram round_trip;    // Command sent → next State received (RoundTripMeter)
  int64_t period_target_ns = 0;  // T; set before the loop (jitter needs it)
  int64_t last_wake_ns = -1;
  uint64_t periods = 0;

  // Returns the period length since the previous wake (or −1 for the first).
  int64_t Record(int64_t planned_ns, int64_t woke_ns, int64_t done_ns) {
    compute.Add(done_ns - woke_ns);
    return RecordArrival(planned_ns, woke_ns);
  }

  // Record() without the compute time (a loop that times it only in some
  // periods adds those to `compute` itself).
  int64_t RecordArrival(int64_t planned_ns, int64_t woke_ns) {
    wake_latency.Add(woke_ns - planned_ns);
    int64_t p = -1;
    if (last_wake_ns >= 0) {
      p = woke_ns - last_wake_ns;
      period.Add(p);
      if (period_target_ns > 0) {
        const int64_t d = p - period_target_ns;
        jitter.Add(d < 0 ? -d : d);
      }
    }
    last_wake_ns = woke_ns;
    ++periods;
    return p;
  }
};

}  // namespace hil::app
