// Reference trajectories x_d(t) with analytic ẋ_d, ẍ_d and the bounds
// B_dp, B_dv, B_da of Assumption 4.
#pragma once

#include <cmath>
#include <cstdint>

#include "common/math/scalar_math.hpp"
#include "common/model/fields.hpp"
#include "common/model/reference_sample.hpp"

namespace hil::model {

enum class ReferenceShape : uint8_t {
  // x_d = offset + amplitude·sin(ω t + phase)
  kSinusoid = 0,
  // Minimum-jerk move from `start` to `goal` over [t_start, t_start + duration],
  // held before and after: x_d = x0 + (x1 − x0)(10s³ − 15s⁴ + 6s⁵), s = (t − t0)/D.
  kMinimumJerk = 1,
};

}  // namespace hil::model

template <>
struct hil::fields::EnumTable<hil::model::ReferenceShape> {
  static constexpr const char* kType = "model::ReferenceShape";
  static constexpr EnumName<model::ReferenceShape> kNames[] = {
      {model::ReferenceShape::kSinusoid, "sinusoid", "kSinusoid"},
      {model::ReferenceShape::kMinimumJerk, "minimum_jerk", "kMinimumJerk"},
  };
};

namespace hil::model {

struct ReferenceBounds {
  double position_rad;      // B_dp
  double velocity_rad_s;    // B_dv
  double acceleration_rad_s2;  // B_da
};

template <typename R>
struct ReferenceTrajectory {
  ReferenceShape shape = ReferenceShape::kSinusoid;
  // Sinusoid
  R offset_rad = R(0);
  R amplitude_rad = R(0);
  R angular_frequency_rad_s = R(0);
  R phase_rad = R(0);
  // Minimum jerk
  R start_rad = R(0);
  R goal_rad = R(0);
  R t_start_s = R(0);
  R duration_s = R(1);

  [[nodiscard]] ReferenceSample<R> At(R t_s) const {
    if (shape == ReferenceShape::kSinusoid) {
      const R w = angular_frequency_rad_s;
      const R arg = w * t_s + phase_rad;
      const R s = math::Sin(arg);
      const R c = math::Cos(arg);
      return {offset_rad + amplitude_rad * s, amplitude_rad * w * c, -amplitude_rad * w * w * s};
    }
    const R d = goal_rad - start_rad;
    if (t_s <= t_start_s) return {start_rad, R(0), R(0)};
    if (t_s >= t_start_s + duration_s) return {goal_rad, R(0), R(0)};
    const R s = (t_s - t_start_s) / duration_s;
    const R s2 = s * s, s3 = s2 * s;
    const R p = s3 * (R(10) - R(15) * s + R(6) * s2);
    const R v = R(30) * s2 * (R(1) - R(2) * s + s2) / duration_s;
    const R a = R(60) * s * (R(1) - R(3) * s + R(2) * s2) / (duration_s * duration_s);
    return {start_rad + d * p, d * v, d * a};
  }

  // Tight bounds of Assumption 4 (analytic).
  [[nodiscard]] ReferenceBounds Bounds() const {
    if (shape == ReferenceShape::kSinusoid) {
      const double a = std::fabs(static_cast<double>(amplitude_rad));
      const double w = std::fabs(static_cast<double>(angular_frequency_rad_s));
      return {std::fabs(static_cast<double>(offset_rad)) + a, a * w, a * w * w};
    }
    const double d = std::fabs(static_cast<double>(goal_rad - start_rad));
    const double dur = static_cast<double>(duration_s);
    const double p = std::fmax(std::fabs(static_cast<double>(start_rad)),
                               std::fabs(static_cast<double>(goal_rad)));
    // max of 30 s²(1−s)² is 30/16 at s = 1/2; max |60 s(1−3s+2s²)| is
    // 10/sqrt(3) at s = (3 ∓ sqrt 3)/6.
    return {p, d * 30.0 / 16.0 / dur, d * 10.0 / std::sqrt(3.0) / (dur * dur)};
  }

  // [reference]. The sinusoid's frequency may instead be given as
  // frequency_hz (the loader: exactly one of the two).
  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Optional;
    using fields::Range;
    using fields::Required;
    const char* const kSine = fields::KeyOf(ReferenceShape::kSinusoid);
    const char* const kJerk = fields::KeyOf(ReferenceShape::kMinimumJerk);
    v(Required("shape", "", Range::Any(), "sinusoid or minimum_jerk"), s.shape...);
    v(Optional("offset_rad", "rad", Range::Any(), "offset").When(kSine), s.offset_rad...);
    v(Required("amplitude_rad", "rad", Range::NonNegative(), "amplitude").When(kSine),
      s.amplitude_rad...);
    v(Optional("angular_frequency_rad_s", "rad/s", Range::NonNegative(),
               "ω (exactly one of this and frequency_hz = ω / 2π)")
          .DefaultText("from frequency_hz")
          .When(kSine),
      s.angular_frequency_rad_s...);
    v(Optional("phase_rad", "rad", Range::Any(), "phase").When(kSine), s.phase_rad...);
    v(Required("start_rad", "rad", Range::Any(), "start").When(kJerk), s.start_rad...);
    v(Required("goal_rad", "rad", Range::Any(), "goal").When(kJerk), s.goal_rad...);
    v(Optional("t_start_s", "s", Range::NonNegative(), "start of the move").When(kJerk),
      s.t_start_s...);
    v(Required("duration_s", "s", Range::Positive(), "length of the move").When(kJerk),
      s.duration_s...);
  }

  template <typename To>
  [[nodiscard]] ReferenceTrajectory<To> Cast() const {
    return fields::CastFields<ReferenceTrajectory<To>>(*this);
  }
};

}  // namespace hil::model
