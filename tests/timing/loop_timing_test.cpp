// firmware/app/loop_timing.hpp: histogram quantiles against a sorted-array
// reference, the skip policy of PeriodScheduler on a fake clock (grid, no
// drift, no catch-up burst), the safe-state rule (k = 3 consecutive), the
// round-trip meter and LoopTiming's jitter. All deterministic, all strict.
#include "firmware/app/loop_timing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

namespace {

using hil::app::DurationHistogram;
using hil::app::kSafeStateAfterOverruns;
using hil::app::LoopTiming;
using hil::app::PeriodScheduler;
using hil::app::RoundTripMeter;

constexpr int64_t kT = 1000000;  // 1 ms [ns]

// What Quantile(q) must return: the order statistic of rank floor(q(n−1)),
// rounded up to its bin's upper edge, capped at the max; the max in overflow.
template <std::size_t kBins, uint32_t kBinNs>
uint64_t Reference(std::vector<int64_t> v, double q) {
  std::sort(v.begin(), v.end());
  const uint64_t x = static_cast<uint64_t>(
      std::max<int64_t>(0, v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]));
  const uint64_t max = static_cast<uint64_t>(std::max<int64_t>(0, v.back()));
  const uint64_t bin = x / kBinNs;
  if (bin >= kBins - 1) return max;
  return std::min<uint64_t>((bin + 1) * kBinNs, max);
}

TEST(DurationHistogram, QuantilesMatchSortedArrayReference) {
  std::mt19937_64 rng(12345);
  std::lognormal_distribution<double> dist(11.0, 1.2);  // ~60 µs median, long tail
  for (int trial = 0; trial < 20; ++trial) {
    DurationHistogram<2000, 1000> h;
    std::vector<int64_t> v;
    const int n = 1 + trial * 517;
    for (int i = 0; i < n; ++i) {
      const int64_t x = static_cast<int64_t>(dist(rng));
      v.push_back(x);
      h.Add(x);
    }
    ASSERT_EQ(h.count(), static_cast<uint64_t>(n));
    for (double q : {0.0, 0.1, 0.5, 0.9, 0.99, 0.999, 1.0}) {
      EXPECT_EQ(h.Quantile(q), (Reference<2000, 1000>(v, q))) << "n " << n << " q " << q;
    }
    EXPECT_EQ(h.max(), static_cast<uint64_t>(*std::max_element(v.begin(), v.end())));
  }
}

TEST(DurationHistogram, QuantileIsWithinOneBinAboveTheExactValue) {
  DurationHistogram<100, 1000> h;
  std::vector<int64_t> v;
  for (int64_t x = 0; x < 50000; x += 37) {
    v.push_back(x);
    h.Add(x);
  }
  std::sort(v.begin(), v.end());
  for (double q : {0.5, 0.99, 0.999}) {
    const auto exact = static_cast<uint64_t>(v[static_cast<std::size_t>(q * (v.size() - 1))]);
    EXPECT_GE(h.Quantile(q), exact);
    EXPECT_LT(h.Quantile(q), exact + 1000);
  }
}

TEST(DurationHistogram, OverflowBinReportsTheExactMaxNotTheRangeEdge) {
  DurationHistogram<10, 1000> h;  // range 10 µs
  for (int i = 0; i < 98; ++i) h.Add(500);
  h.Add(50000);
  h.Add(70000);
  EXPECT_EQ(h.overflow(), 2u);
  EXPECT_EQ(h.Quantile(0.5), 1000u);  // upper edge of the 500 ns sample's bin
  EXPECT_EQ(h.Quantile(1.0), 70000u);
  EXPECT_EQ(h.Quantile(0.995), 70000u);
}

TEST(DurationHistogram, NegativeDurationsCountAsZeroAndEmptyGivesZero) {
  DurationHistogram<10, 1000> h;
  EXPECT_EQ(h.Quantile(0.5), 0u);
  h.Add(-5);
  EXPECT_EQ(h.count(), 1u);
  EXPECT_EQ(h.bin(0), 1u);
  EXPECT_EQ(h.max(), 0u);
}

TEST(PeriodScheduler, OnTimeWorkNeverSkipsAndStaysOnTheGrid) {
  PeriodScheduler s(0, kT);
  EXPECT_EQ(s.first_wake_ns(), kT);
  for (int k = 0; k < 100; ++k) {
    const int64_t wake = s.next_wake_ns();
    EXPECT_EQ(wake, kT + k * kT);
    EXPECT_EQ(s.Finish(wake + kT / 2), 0u);
  }
  EXPECT_EQ(s.total_skipped(), 0u);
  EXPECT_EQ(s.overrun_periods(), 0u);
}

TEST(PeriodScheduler, ThreeAndAHalfPeriodOverrunSkipsExactlyTheMissedWakes) {
  PeriodScheduler s(0, kT);
  const int64_t w0 = s.next_wake_ns();
  // Work starting at w0 ends 3.5 T later: wakes w0+T, w0+2T, w0+3T are gone.
  EXPECT_EQ(s.Finish(w0 + 3 * kT + kT / 2), 3u);
  EXPECT_EQ(s.next_wake_ns(), w0 + 4 * kT);  // first grid instant in the future
  EXPECT_EQ(s.total_skipped(), 3u);
  EXPECT_EQ(s.overrun_periods(), 1u);
  EXPECT_EQ(s.consecutive_overruns(), 1u);
  // The next period is on time again: exactly one wake per period, no burst.
  EXPECT_EQ(s.Finish(w0 + 4 * kT + 10), 0u);
  EXPECT_EQ(s.next_wake_ns(), w0 + 5 * kT);
  EXPECT_EQ(s.consecutive_overruns(), 0u);
}

TEST(PeriodScheduler, EndingExactlyOnTheNextWakeIsAnOverrun) {
  PeriodScheduler s(0, kT);
  const int64_t w0 = s.next_wake_ns();
  EXPECT_EQ(s.Finish(w0 + kT - 1), 0u);
  EXPECT_EQ(s.Finish(w0 + 2 * kT), 1u);
  EXPECT_EQ(s.next_wake_ns(), w0 + 3 * kT);
}

TEST(PeriodScheduler, NoDriftOverTenThousandPeriodsWithFakeClock) {
  // Fake clock: wake-up latency and compute from a fixed pseudo-random
  // sequence, with occasional long stalls. Invariants after every period.
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int64_t> lat(0, 300000), work(10000, 400000);
  std::uniform_int_distribution<int> stall(0, 199);
  const int64_t start = 123456789;
  PeriodScheduler s(start, kT);
  const int64_t w0 = s.first_wake_ns();
  int64_t now = 0;
  for (int k = 0; k < 10000; ++k) {
    const int64_t planned = s.next_wake_ns();
    ASSERT_EQ((planned - w0) % kT, 0) << "off the grid at period " << k;
    ASSERT_GE(planned, now);  // the plan is never in the past when we sleep
    const int64_t woke = planned + lat(rng);
    now = woke + work(rng) + (stall(rng) == 0 ? 5 * kT / 2 : 0);
    const uint32_t skipped = s.Finish(now);
    ASSERT_EQ(s.next_wake_ns(),
              w0 + static_cast<int64_t>(s.finished() + s.total_skipped()) * kT);
    ASSERT_LE(s.next_wake_ns() - kT, now);
    ASSERT_LT(now, s.next_wake_ns());
    ASSERT_EQ(skipped > 0, now >= planned + kT);
  }
  EXPECT_EQ(s.finished(), 10000u);
  EXPECT_GT(s.total_skipped(), 0u);
  // Slots accounted for: periods + skipped = elapsed grid slots.
  EXPECT_EQ(static_cast<int64_t>(s.finished() + s.total_skipped()), (now - w0) / kT + 1);
}

TEST(PeriodScheduler, WithoutOverrunsTheLastWakeIsExactlyFirstPlusNT) {
  PeriodScheduler s(0, kT);
  const int64_t w0 = s.first_wake_ns();
  int64_t last = 0;
  for (int k = 0; k < 10000; ++k) {
    last = s.next_wake_ns();
    ASSERT_EQ(s.Finish(last + 999999), 0u);
  }
  EXPECT_EQ(last, w0 + 9999 * kT);
}

TEST(PeriodScheduler, SafeStateDueAfterThreeConsecutiveOverruns) {
  static_assert(kSafeStateAfterOverruns == 3, "docs/timing.md and this test say k = 3");
  PeriodScheduler s(0, kT);
  auto overrun = [&] { (void)s.Finish(s.next_wake_ns() + kT + 1); };
  auto on_time = [&] { (void)s.Finish(s.next_wake_ns() + 1); };
  overrun();
  EXPECT_FALSE(s.safe_state_due());
  overrun();
  EXPECT_FALSE(s.safe_state_due());
  overrun();
  EXPECT_TRUE(s.safe_state_due());
  overrun();
  EXPECT_TRUE(s.safe_state_due());
  on_time();
  EXPECT_FALSE(s.safe_state_due());
  EXPECT_EQ(s.longest_overrun_streak(), 4u);
}

TEST(PeriodScheduler, TwoOverrunsThenOneGoodPeriodDoNotTriggerTheSafeState) {
  PeriodScheduler s(0, kT);
  for (int round = 0; round < 50; ++round) {
    (void)s.Finish(s.next_wake_ns() + kT + 1);
    (void)s.Finish(s.next_wake_ns() + 2 * kT + 1);
    ASSERT_FALSE(s.safe_state_due());
    (void)s.Finish(s.next_wake_ns() + 1);
    ASSERT_FALSE(s.safe_state_due());
    ASSERT_EQ(s.consecutive_overruns(), 0u);
  }
  EXPECT_EQ(s.overrun_periods(), 100u);
  EXPECT_EQ(s.total_skipped(), 150u);
  EXPECT_EQ(s.longest_overrun_streak(), 2u);
}

TEST(RoundTripMeter, MeasuresFromFirstCommandSendToTheFollowingState) {
  RoundTripMeter m;
  EXPECT_EQ(m.OnStateReceived(3, 100), -1);  // nothing pending
  m.OnCommandSent(3, 1000);                  // answers State 3
  m.OnCommandSent(3, 2000);                  // re-sent (stale period): keeps 1000
  EXPECT_EQ(m.OnStateReceived(4, 2700), 1700);
  EXPECT_EQ(m.OnStateReceived(5, 3000), -1);  // consumed
  m.OnCommandSent(15, 5000);                  // counter wraps: wants 0
  EXPECT_EQ(m.OnStateReceived(0, 5600), 600);
  m.OnCommandSent(1, 7000);
  EXPECT_EQ(m.OnStateReceived(3, 7500), -1);  // State 2 lost: dropped, counted
  EXPECT_EQ(m.unmatched(), 1u);
}

TEST(LoopTiming, RecordsWakeComputePeriodAndAbsoluteJitter) {
  LoopTiming<100, 1000> t;
  t.period_target_ns = kT;
  EXPECT_EQ(t.Record(kT, kT + 5000, kT + 9000), -1);
  EXPECT_EQ(t.Record(2 * kT, 2 * kT + 2000, 2 * kT + 4000), kT - 3000);
  EXPECT_EQ(t.Record(3 * kT, 3 * kT + 9000, 3 * kT + 9500), kT + 7000);
  EXPECT_EQ(t.periods, 3u);
  EXPECT_EQ(t.wake_latency.max(), 9000u);
  EXPECT_EQ(t.compute.max(), 4000u);
  EXPECT_EQ(t.period.count(), 2u);
  EXPECT_EQ(t.jitter.count(), 2u);
  EXPECT_EQ(t.jitter.max(), 7000u);
  EXPECT_EQ(t.jitter.bin(3), 1u);  // |−3000| lands in [3, 4) µs
}

}  // namespace
