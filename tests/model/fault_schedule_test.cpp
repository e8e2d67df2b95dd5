// Δ(t) schedule, Assumption 3: each Validate() error, and the look-ups the
// plant emulator uses (ValueAt, NextSwitchIn).
#include "common/model/fault_schedule.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>

namespace hil::model {
namespace {

FaultSchedule Example1Schedule() {
  FaultSchedule s;
  EXPECT_TRUE(s.Add(0.0, 1.0));
  EXPECT_TRUE(s.Add(30.0, 0.7));
  EXPECT_TRUE(s.Add(70.0, 1.0));
  s.set_delta_min(0.7);
  s.set_min_dwell_s(1.0);
  return s;
}

ScheduleError Check(const FaultSchedule& s, std::size_t* index = nullptr) {
  return s.Validate(index);
}

TEST(FaultSchedule, AcceptsPaperSchedules) {
  EXPECT_EQ(Check(Example1Schedule()), ScheduleError::kOk);
  FaultSchedule e2;
  ASSERT_TRUE(e2.Add(0.0, 1.0) && e2.Add(10.0, 0.5) && e2.Add(30.0, 0.8) && e2.Add(40.0, 1.0));
  e2.set_delta_min(0.5);
  e2.set_min_dwell_s(1.0);
  EXPECT_EQ(Check(e2), ScheduleError::kOk);
  EXPECT_EQ(Check(FaultSchedule::Healthy()), ScheduleError::kOk);
}

TEST(FaultSchedule, RejectsEmptySchedule) {
  EXPECT_EQ(Check(FaultSchedule{}), ScheduleError::kEmpty);
}

TEST(FaultSchedule, RejectsFirstSegmentNotAtZero) {
  FaultSchedule s;
  ASSERT_TRUE(s.Add(0.5, 1.0));
  std::size_t i = 99;
  EXPECT_EQ(Check(s, &i), ScheduleError::kFirstNotAtZero);
  EXPECT_EQ(i, 0U);
}

TEST(FaultSchedule, RejectsNonIncreasingTimes) {
  FaultSchedule equal;
  ASSERT_TRUE(equal.Add(0.0, 1.0) && equal.Add(5.0, 0.9) && equal.Add(5.0, 0.8));
  equal.set_delta_min(0.5);
  std::size_t i = 0;
  EXPECT_EQ(Check(equal, &i), ScheduleError::kTimesNotIncreasing);
  EXPECT_EQ(i, 2U);
  FaultSchedule back;
  ASSERT_TRUE(back.Add(0.0, 1.0) && back.Add(5.0, 0.9) && back.Add(3.0, 0.8));
  back.set_delta_min(0.5);
  EXPECT_EQ(Check(back, &i), ScheduleError::kTimesNotIncreasing);
  EXPECT_EQ(i, 2U);
}

TEST(FaultSchedule, RejectsDwellShorterThanMinimum) {
  FaultSchedule s;
  ASSERT_TRUE(s.Add(0.0, 1.0) && s.Add(2.0, 0.8) && s.Add(2.5, 1.0));
  s.set_delta_min(0.8);
  s.set_min_dwell_s(1.0);
  std::size_t i = 0;
  EXPECT_EQ(Check(s, &i), ScheduleError::kDwellTooShort);
  EXPECT_EQ(i, 2U);
  s.set_min_dwell_s(0.5);  // exactly the dwell: allowed
  EXPECT_EQ(Check(s), ScheduleError::kOk);
}

TEST(FaultSchedule, RejectsValueOutsideDeltaMinToOne) {
  for (double bad : {0.6, 1.0001, 0.0, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    FaultSchedule s;
    ASSERT_TRUE(s.Add(0.0, 1.0) && s.Add(10.0, bad));
    s.set_delta_min(0.7);
    std::size_t i = 0;
    EXPECT_EQ(Check(s, &i), ScheduleError::kValueOutOfRange) << bad;
    EXPECT_EQ(i, 1U);
  }
  FaultSchedule edge;  // δ_m itself is allowed
  ASSERT_TRUE(edge.Add(0.0, 0.7));
  edge.set_delta_min(0.7);
  EXPECT_EQ(Check(edge), ScheduleError::kOk);
}

TEST(FaultSchedule, RejectsDeltaMinOutsideZeroToOne) {
  for (double bad : {0.0, -0.2, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    FaultSchedule s = Example1Schedule();
    s.set_delta_min(bad);
    EXPECT_EQ(Check(s), ScheduleError::kDeltaMinOutOfRange) << bad;
  }
  FaultSchedule one = FaultSchedule::Healthy();
  one.set_delta_min(1.0);
  EXPECT_EQ(Check(one), ScheduleError::kOk);
}

TEST(FaultSchedule, RejectsMoreSegmentsThanCapacity) {
  FaultSchedule s;
  for (std::size_t i = 0; i < FaultSchedule::kMaxSegments; ++i) {
    ASSERT_TRUE(s.Add(static_cast<double>(i), 1.0));
  }
  EXPECT_EQ(Check(s), ScheduleError::kOk);
  EXPECT_FALSE(s.Add(100.0, 1.0));
  EXPECT_EQ(s.size(), FaultSchedule::kMaxSegments);
  EXPECT_EQ(Check(s), ScheduleError::kTooManySegments);
}

TEST(FaultSchedule, RejectsJumpLargerThanBound) {
  FaultSchedule s;
  ASSERT_TRUE(s.Add(0.0, 1.0) && s.Add(10.0, 0.8) && s.Add(20.0, 0.5));
  s.set_delta_min(0.5);
  s.set_max_jump(0.25);
  std::size_t i = 0;
  EXPECT_EQ(Check(s, &i), ScheduleError::kJumpTooLarge);
  EXPECT_EQ(i, 2U);  // 1 → 0.8 is fine, 0.8 → 0.5 is not
  s.set_max_jump(0.3 + 1e-12);
  EXPECT_EQ(Check(s), ScheduleError::kOk);
}

TEST(FaultSchedule, EveryErrorHasAMessage) {
  for (auto e : {ScheduleError::kOk, ScheduleError::kEmpty, ScheduleError::kTooManySegments,
                 ScheduleError::kFirstNotAtZero, ScheduleError::kTimesNotIncreasing,
                 ScheduleError::kDwellTooShort, ScheduleError::kValueOutOfRange,
                 ScheduleError::kDeltaMinOutOfRange, ScheduleError::kJumpTooLarge}) {
    EXPECT_STRNE(ToString(e), "?");
  }
}

TEST(FaultSchedule, ValueAtHoldsEachSegmentOnHalfOpenInterval) {
  const FaultSchedule s = Example1Schedule();
  EXPECT_EQ(s.ValueAt(-1.0), 1.0);
  EXPECT_EQ(s.ValueAt(0.0), 1.0);
  EXPECT_EQ(s.ValueAt(29.999999), 1.0);
  EXPECT_EQ(s.ValueAt(30.0), 0.7);  // Δ = 0.7 for 30 ≤ t < 70 (eq. (14))
  EXPECT_EQ(s.ValueAt(50.0), 0.7);
  EXPECT_EQ(s.ValueAt(69.999999), 0.7);
  EXPECT_EQ(s.ValueAt(70.0), 1.0);
  EXPECT_EQ(s.ValueAt(1e9), 1.0);
}

TEST(FaultSchedule, NextSwitchInFindsSwitchStrictlyInsideInterval) {
  const FaultSchedule s = Example1Schedule();
  EXPECT_EQ(s.NextSwitchIn(29.9995, 30.0005), 30.0);
  EXPECT_EQ(s.NextSwitchIn(0.0, 100.0), 30.0);  // the first one
  EXPECT_EQ(s.NextSwitchIn(30.0, 30.1), 30.1);  // at t0: not inside
  EXPECT_EQ(s.NextSwitchIn(29.9, 30.0), 30.0);  // at t1: returns t1 anyway
  EXPECT_EQ(s.NextSwitchIn(31.0, 32.0), 32.0);
  EXPECT_EQ(s.NextSwitchIn(30.0, 80.0), 70.0);
}

}  // namespace
}  // namespace hil::model
