// Δ(t) schedule, Assumption 3: each Validate() error, and the look-ups the
// plant emulator uses (ValueAt, NextSwitchIn).
#include "common/model/fault_schedule.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "tests/support/case_name.hpp"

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

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A schedule written out: its segments (t [s], Δ) and the bounds that are set
// (unset ones keep FaultSchedule's defaults), and what Validate() says of it.
struct ScheduleCase {
  const char* name;
  std::vector<std::pair<double, double>> segments;
  std::optional<double> delta_min, min_dwell_s, max_jump;
  ScheduleError error = ScheduleError::kOk;
  std::optional<std::size_t> index = std::nullopt;  // the segment Validate() names
};

FaultSchedule Make(const ScheduleCase& c) {
  FaultSchedule s;
  for (const auto& [t_s, delta] : c.segments) EXPECT_TRUE(s.Add(t_s, delta)) << t_s;
  if (c.delta_min) s.set_delta_min(*c.delta_min);
  if (c.min_dwell_s) s.set_min_dwell_s(*c.min_dwell_s);
  if (c.max_jump) s.set_max_jump(*c.max_jump);
  return s;
}

// The case by its name in failure messages.
void PrintTo(const ScheduleCase& c, std::ostream* os) { *os << c.name; }

class FaultScheduleValidate : public ::testing::TestWithParam<ScheduleCase> {};

TEST_P(FaultScheduleValidate, ReportsTheErrorAndItsSegment) {
  const ScheduleCase& c = GetParam();
  std::size_t i = 99;
  EXPECT_EQ(Check(Make(c), &i), c.error);
  if (c.index) {
    EXPECT_EQ(i, *c.index);
  }
}

const std::vector<std::pair<double, double>> kExample1{{0.0, 1.0}, {30.0, 0.7}, {70.0, 1.0}};
const std::vector<std::pair<double, double>> kDwell{{0.0, 1.0}, {2.0, 0.8}, {2.5, 1.0}};
const std::vector<std::pair<double, double>> kJump{{0.0, 1.0}, {10.0, 0.8}, {20.0, 0.5}};

// Accepted: the paper's schedules, and each bound met exactly.
INSTANTIATE_TEST_SUITE_P(
    Accepts, FaultScheduleValidate,
    ::testing::Values(
        ScheduleCase{"Example1", kExample1, 0.7, 1.0, {}},
        ScheduleCase{"Example2", {{0.0, 1.0}, {10.0, 0.5}, {30.0, 0.8}, {40.0, 1.0}}, 0.5, 1.0, {}},
        ScheduleCase{"DwellExactlyTheMinimum", kDwell, 0.8, 0.5, {}},
        ScheduleCase{"ValueAtDeltaMin", {{0.0, 0.7}}, 0.7, {}, {}},
        ScheduleCase{"JumpWithinBound", kJump, 0.5, {}, 0.3 + 1e-12}),
    hil::testing::CaseName());

// Refused, one error each: the error code and the segment it names.
INSTANTIATE_TEST_SUITE_P(
    Rejects, FaultScheduleValidate,
    ::testing::Values(
        ScheduleCase{"Empty", {}, {}, {}, {}, ScheduleError::kEmpty},
        ScheduleCase{
            "FirstSegmentNotAtZero", {{0.5, 1.0}}, {}, {}, {}, ScheduleError::kFirstNotAtZero, 0},
        ScheduleCase{"EqualTimes",
                     {{0.0, 1.0}, {5.0, 0.9}, {5.0, 0.8}},
                     0.5,
                     {},
                     {},
                     ScheduleError::kTimesNotIncreasing,
                     2},
        ScheduleCase{"TimeGoingBack",
                     {{0.0, 1.0}, {5.0, 0.9}, {3.0, 0.8}},
                     0.5,
                     {},
                     {},
                     ScheduleError::kTimesNotIncreasing,
                     2},
        ScheduleCase{
            "DwellShorterThanMinimum", kDwell, 0.8, 1.0, {}, ScheduleError::kDwellTooShort, 2},
        ScheduleCase{"ValueBelowDeltaMin",
                     {{0.0, 1.0}, {10.0, 0.6}},
                     0.7,
                     {},
                     {},
                     ScheduleError::kValueOutOfRange,
                     1},
        ScheduleCase{"ValueAboveOne",
                     {{0.0, 1.0}, {10.0, 1.0001}},
                     0.7,
                     {},
                     {},
                     ScheduleError::kValueOutOfRange,
                     1},
        ScheduleCase{"ValueZero",
                     {{0.0, 1.0}, {10.0, 0.0}},
                     0.7,
                     {},
                     {},
                     ScheduleError::kValueOutOfRange,
                     1},
        ScheduleCase{"ValueNegative",
                     {{0.0, 1.0}, {10.0, -1.0}},
                     0.7,
                     {},
                     {},
                     ScheduleError::kValueOutOfRange,
                     1},
        ScheduleCase{"ValueNaN",
                     {{0.0, 1.0}, {10.0, kNaN}},
                     0.7,
                     {},
                     {},
                     ScheduleError::kValueOutOfRange,
                     1},
        ScheduleCase{"DeltaMinZero", kExample1, 0.0, 1.0, {}, ScheduleError::kDeltaMinOutOfRange},
        ScheduleCase{
            "DeltaMinNegative", kExample1, -0.2, 1.0, {}, ScheduleError::kDeltaMinOutOfRange},
        ScheduleCase{
            "DeltaMinAboveOne", kExample1, 1.5, 1.0, {}, ScheduleError::kDeltaMinOutOfRange},
        ScheduleCase{"DeltaMinNaN", kExample1, kNaN, 1.0, {}, ScheduleError::kDeltaMinOutOfRange},
        // 1 -> 0.8 is within 0.25, 0.8 -> 0.5 is not.
        ScheduleCase{"JumpLargerThanBound", kJump, 0.5, {}, 0.25, ScheduleError::kJumpTooLarge, 2}),
    hil::testing::CaseName());

TEST(FaultSchedule, AcceptsTheHealthySchedule) {
  FaultSchedule s = FaultSchedule::Healthy();
  EXPECT_EQ(Check(s), ScheduleError::kOk);
  s.set_delta_min(1.0);  // δ_m = 1 itself is allowed
  EXPECT_EQ(Check(s), ScheduleError::kOk);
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
