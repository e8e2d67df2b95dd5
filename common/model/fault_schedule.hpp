// Loss of effectiveness Δ(t), Assumption 3: piecewise constant with values in
// [δ_m, 1], δ_m ∈ (0, 1], strictly increasing switch times and a minimum dwell
// τ_d between switches. Segment i holds on [t_i, t_{i+1}); the first starts at
// t = 0 (the paper's eqs. (14), (16) use this convention).
//
// Fixed capacity, no heap. Validate() names the first violated condition.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace hil::model {

enum class ScheduleError : uint8_t {
  kOk = 0,
  kEmpty,
  kTooManySegments,
  kFirstNotAtZero,
  kTimesNotIncreasing,
  kDwellTooShort,
  kValueOutOfRange,    // Δ outside [δ_m, 1]
  kDeltaMinOutOfRange, // δ_m outside (0, 1]
  kJumpTooLarge,       // |Δ(t_k+) − Δ(t_k−)| > c
};

[[nodiscard]] inline const char* ToString(ScheduleError e) {
  switch (e) {
    case ScheduleError::kOk: return "ok";
    case ScheduleError::kEmpty: return "schedule is empty";
    case ScheduleError::kTooManySegments: return "too many segments";
    case ScheduleError::kFirstNotAtZero: return "first segment must start at t = 0";
    case ScheduleError::kTimesNotIncreasing: return "switch times must be strictly increasing";
    case ScheduleError::kDwellTooShort: return "dwell between switches below the minimum (tau_d)";
    case ScheduleError::kValueOutOfRange: return "value outside [delta_min, 1]";
    case ScheduleError::kDeltaMinOutOfRange: return "delta_min must be in (0, 1]";
    case ScheduleError::kJumpTooLarge: return "jump between segments exceeds max_jump (c)";
  }
  return "?";
}

class FaultSchedule {
 public:
  static constexpr std::size_t kMaxSegments = 32;

  struct Segment {
    double start_s;
    double delta;  // Δ on [start_s, next start)
  };

  FaultSchedule() = default;

  // A schedule with Δ = 1 throughout.
  static FaultSchedule Healthy() {
    FaultSchedule s;
    s.segments_[0] = {0.0, 1.0};
    s.count_ = 1;
    s.delta_min_ = 1.0;
    return s;
  }

  [[nodiscard]] bool Add(double start_s, double delta) {
    if (count_ >= kMaxSegments) {
      overflow_ = true;
      return false;
    }
    segments_[count_++] = {start_s, delta};
    return true;
  }

  void set_delta_min(double d) { delta_min_ = d; }
  void set_min_dwell_s(double d) { min_dwell_s_ = d; }
  void set_max_jump(double c) { max_jump_ = c; }

  // Checks Assumption 3. On error, *index (if given) is the offending segment.
  [[nodiscard]] ScheduleError Validate(std::size_t* index = nullptr) const {
    auto fail = [&](ScheduleError e, std::size_t i) {
      if (index) *index = i;
      return e;
    };
    if (overflow_) return fail(ScheduleError::kTooManySegments, kMaxSegments);
    if (count_ == 0) return fail(ScheduleError::kEmpty, 0);
    if (!(delta_min_ > 0.0 && delta_min_ <= 1.0)) {
      return fail(ScheduleError::kDeltaMinOutOfRange, 0);
    }
    if (segments_[0].start_s != 0.0) return fail(ScheduleError::kFirstNotAtZero, 0);
    for (std::size_t i = 0; i < count_; ++i) {
      const double v = segments_[i].delta;
      if (!(v >= delta_min_ && v <= 1.0)) return fail(ScheduleError::kValueOutOfRange, i);
      if (i == 0) continue;
      const double dwell = segments_[i].start_s - segments_[i - 1].start_s;
      if (!(dwell > 0.0)) return fail(ScheduleError::kTimesNotIncreasing, i);
      if (dwell < min_dwell_s_) return fail(ScheduleError::kDwellTooShort, i);
      const double jump = v - segments_[i - 1].delta;
      if ((jump < 0 ? -jump : jump) > max_jump_) return fail(ScheduleError::kJumpTooLarge, i);
    }
    return fail(ScheduleError::kOk, 0);
  }

  // Δ(t) for t ≥ 0 (t < 0 gives the first segment).
  [[nodiscard]] double ValueAt(double t_s) const {
    double v = count_ ? segments_[0].delta : 1.0;
    for (std::size_t i = 1; i < count_ && segments_[i].start_s <= t_s; ++i) v = segments_[i].delta;
    return v;
  }

  // The first switch time strictly inside (t0, t1), or t1 if none.
  [[nodiscard]] double NextSwitchIn(double t0_s, double t1_s) const {
    for (std::size_t i = 1; i < count_; ++i) {
      const double ts = segments_[i].start_s;
      if (ts > t0_s && ts < t1_s) return ts;
    }
    return t1_s;
  }

  [[nodiscard]] std::size_t size() const { return count_; }
  [[nodiscard]] const Segment& segment(std::size_t i) const { return segments_[i]; }
  [[nodiscard]] double delta_min() const { return delta_min_; }
  [[nodiscard]] double min_dwell_s() const { return min_dwell_s_; }
  [[nodiscard]] double max_jump() const { return max_jump_; }

 private:
  std::array<Segment, kMaxSegments> segments_{};
  std::size_t count_ = 0;
  bool overflow_ = false;
  double delta_min_ = 1.0;
  double min_dwell_s_ = 0.0;
  double max_jump_ = 1.0;  // Δ ∈ [δ_m, 1] bounds any jump by 1 − δ_m anyway
};

}  // namespace hil::model
