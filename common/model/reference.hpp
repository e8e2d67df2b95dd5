// Reference trajectories x_d(t) with ẋ_d, ẍ_d and the bounds B_dp, B_dv,
// B_da of Assumption 4. Every shape but the table gives its derivatives
// analytically; the table's are a documented smoothing (reference_table.hpp).
//
// MCU-safe: evaluated by the firmware's control law in R = double (host) or
// float (the MCU's float and fixed builds); no heap, no exceptions. The table
// is a view of arrays the host's loader owns: the MCU header refuses it.
#pragma once

#include <cmath>
#include <cstdint>

#include "common/math/scalar_math.hpp"
#include "common/model/fields.hpp"
#include "common/model/reference_sample.hpp"
#include "common/model/reference_table.hpp"

namespace hil::model {

enum class ReferenceShape : uint8_t {
  // x_d = offset + amplitude·sin(ω t + phase)
  kSinusoid = 0,
  // Minimum-jerk move from `start` to `goal` over [t_start, t_start + duration],
  // held before and after: x_d = x0 + (x1 − x0)(10s³ − 15s⁴ + 6s⁵), s = (t − t0)/D.
  kMinimumJerk = 1,
  // x_d = start, and start + step from t_start on. ẋ_d = ẍ_d = 0 throughout:
  // the jump has no bounded derivative, the law sees it as a position error.
  kStep = 2,
  // x_d = start + rate·(clamp(t, t_start, t_end) − t_start); ẋ_d = rate on
  // [t_start, t_end), else 0; ẍ_d = 0.
  kRamp = 3,
  // Trapezoidal-velocity move from `start` to `goal` from t_start: ẍ_d = ±A
  // up to |ẋ_d| = V, cruise, brake (a triangle when the distance is below
  // V²/A). ẋ_d continuous, ẍ_d piecewise constant.
  kTrapezoid = 4,
  // Linear chirp from t = 0: x_d = offset + A·sin φ(t), φ = 2π(f0 t + (f1 − f0)
  // t² / 2D) for t <= D, then the tone f1 on (phase continuous; ẍ_d steps by
  // A·cos φ·2π(f1 − f0)/D at t = D, where the sweep stops).
  kChirp = 5,
  // Rows (t, x_d) of a CSV file, interpolated linearly (reference_table.hpp).
  kTable = 6,
};

}  // namespace hil::model

template <>
struct hil::fields::EnumTable<hil::model::ReferenceShape> {
  static constexpr const char* kType = "model::ReferenceShape";
  static constexpr EnumName<model::ReferenceShape> kNames[] = {
      {model::ReferenceShape::kSinusoid, "sinusoid", "kSinusoid"},
      {model::ReferenceShape::kMinimumJerk, "minimum_jerk", "kMinimumJerk"},
      {model::ReferenceShape::kStep, "step", "kStep"},
      {model::ReferenceShape::kRamp, "ramp", "kRamp"},
      {model::ReferenceShape::kTrapezoid, "trapezoid", "kTrapezoid"},
      {model::ReferenceShape::kChirp, "chirp", "kChirp"},
      {model::ReferenceShape::kTable, "table", "kTable"},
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
  // Sinusoid (offset and amplitude also the chirp's)
  R offset_rad = R(0);
  R amplitude_rad = R(0);
  R angular_frequency_rad_s = R(0);
  R phase_rad = R(0);
  // Minimum jerk (start, t_start also step, ramp, trapezoid; goal also
  // trapezoid; duration also chirp)
  R start_rad = R(0);
  R goal_rad = R(0);
  R t_start_s = R(0);
  R duration_s = R(1);
  // Step, ramp, trapezoid, chirp
  R step_rad = R(0);                 // the step's height [rad]
  R rate_rad_s = R(0);               // the ramp's slope [rad/s]
  R t_end_s = R(1);                  // the ramp's end [s]
  R max_velocity_rad_s = R(1);       // trapezoid V [rad/s]
  R max_acceleration_rad_s2 = R(1);  // trapezoid A [rad/s²]
  R f0_hz = R(0);                    // chirp start frequency [Hz]
  R f1_hz = R(0);                    // chirp end frequency [Hz]
  // Table: rows owned by the loader (not in the field list: no TOML key holds it).
  ReferenceTableView table{};

  // The sinusoid (the paper's reference, evaluated every period by the law
  // and the recorder) inline; every other shape through OtherShapeAt.
  [[nodiscard, gnu::always_inline]] ReferenceSample<R> At(R t_s) const {
    if (shape == ReferenceShape::kSinusoid) {
      const R w = angular_frequency_rad_s;
      const R arg = w * t_s + phase_rad;
      const R s = math::Sin(arg);
      const R c = math::Cos(arg);
      return {offset_rad + amplitude_rad * s, amplitude_rad * w * c, -amplitude_rad * w * w * s};
    }
    return OtherShapeAt(t_s);
  }

  [[nodiscard]] ReferenceSample<R> OtherShapeAt(R t_s) const {
    switch (shape) {
      case ReferenceShape::kSinusoid:
        break;  // At
      case ReferenceShape::kMinimumJerk:
        return MinimumJerkAt(t_s);
      case ReferenceShape::kStep:
        return {t_s >= t_start_s ? start_rad + step_rad : start_rad, R(0), R(0)};
      case ReferenceShape::kRamp: {
        if (t_s < t_start_s) return {start_rad, R(0), R(0)};
        if (t_s >= t_end_s) return {start_rad + rate_rad_s * (t_end_s - t_start_s), R(0), R(0)};
        return {start_rad + rate_rad_s * (t_s - t_start_s), rate_rad_s, R(0)};
      }
      case ReferenceShape::kTrapezoid:
        return TrapezoidAt(t_s);
      case ReferenceShape::kChirp:
        return ChirpAt(t_s);
      case ReferenceShape::kTable: {
        const ReferenceSample<double> s = table.At(static_cast<double>(t_s));
        return {static_cast<R>(s.position_rad), static_cast<R>(s.velocity_rad_s),
                static_cast<R>(s.acceleration_rad_s2)};
      }
    }
    return {R(0), R(0), R(0)};
  }

  // Bounds of Assumption 4: tight for the sinusoid, minimum jerk, step, ramp
  // and trapezoid; upper bounds for the chirp and the table.
  [[nodiscard]] ReferenceBounds Bounds() const {
    const auto d = [](R v) { return static_cast<double>(v); };
    switch (shape) {
      case ReferenceShape::kSinusoid: {
        const double a = std::fabs(d(amplitude_rad));
        const double w = std::fabs(d(angular_frequency_rad_s));
        return {std::fabs(d(offset_rad)) + a, a * w, a * w * w};
      }
      case ReferenceShape::kMinimumJerk: {
        const double dist = std::fabs(d(goal_rad - start_rad));
        const double dur = d(duration_s);
        // max of 30 s²(1−s)² is 30/16 at s = 1/2; max |60 s(1−3s+2s²)| is
        // 10/sqrt(3) at s = (3 ∓ sqrt 3)/6.
        return {std::fmax(std::fabs(d(start_rad)), std::fabs(d(goal_rad))),
                dist * 30.0 / 16.0 / dur, dist * 10.0 / std::sqrt(3.0) / (dur * dur)};
      }
      case ReferenceShape::kStep:
        return {std::fmax(std::fabs(d(start_rad)), std::fabs(d(start_rad + step_rad))), 0.0, 0.0};
      case ReferenceShape::kRamp: {
        const double end = d(start_rad) + d(rate_rad_s) * (d(t_end_s) - d(t_start_s));
        return {std::fmax(std::fabs(d(start_rad)), std::fabs(end)), std::fabs(d(rate_rad_s)), 0.0};
      }
      case ReferenceShape::kTrapezoid: {
        const double dist = std::fabs(d(goal_rad - start_rad));
        const double a = d(max_acceleration_rad_s2);
        return {std::fmax(std::fabs(d(start_rad)), std::fabs(d(goal_rad))),
                std::fmin(d(max_velocity_rad_s), std::sqrt(dist * a)), dist > 0.0 ? a : 0.0};
      }
      case ReferenceShape::kChirp: {
        constexpr double kTwoPi = 6.283185307179586;
        const double a = std::fabs(d(amplitude_rad));
        const double w = kTwoPi * std::fmax(std::fabs(d(f0_hz)), std::fabs(d(f1_hz)));
        const double wdot = kTwoPi * std::fabs(d(f1_hz - f0_hz)) / d(duration_s);
        return {std::fabs(d(offset_rad)) + a, a * w, a * (w * w + wdot)};
      }
      case ReferenceShape::kTable:
        return TableBounds();
    }
    return {0.0, 0.0, 0.0};
  }

  // [reference]. The sinusoid's frequency may instead be given as
  // frequency_hz (the loader: exactly one of the two); the table's rows come
  // from table_file (the loader reads it, reference_csv.hpp).
  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Optional;
    using fields::Range;
    using fields::Required;
    v(Required("shape", "", Range::Any(),
               "sinusoid, minimum_jerk, step, ramp, trapezoid, chirp or table"),
      s.shape...);
    v(Optional("offset_rad", "rad", Range::Any(), "offset").When("sinusoid, chirp"),
      s.offset_rad...);
    v(Required("amplitude_rad", "rad", Range::NonNegative(), "amplitude").When("sinusoid, chirp"),
      s.amplitude_rad...);
    v(Optional("angular_frequency_rad_s", "rad/s", Range::NonNegative(),
               "ω (exactly one of this and frequency_hz = ω / 2π)")
          .DefaultText("from frequency_hz")
          .When("sinusoid"),
      s.angular_frequency_rad_s...);
    v(Optional("phase_rad", "rad", Range::Any(), "phase").When("sinusoid"), s.phase_rad...);
    v(Required("start_rad", "rad", Range::Any(), "start (the level before the move)")
          .When("minimum_jerk, step, ramp, trapezoid"),
      s.start_rad...);
    v(Required("goal_rad", "rad", Range::Any(), "goal").When("minimum_jerk, trapezoid"),
      s.goal_rad...);
    v(Optional("t_start_s", "s", Range::NonNegative(), "start of the move")
          .When("minimum_jerk, step, ramp, trapezoid"),
      s.t_start_s...);
    v(Required("duration_s", "s", Range::Positive(),
               "length of the move (chirp: of the sweep f0 -> f1)")
          .When("minimum_jerk, chirp"),
      s.duration_s...);
    v(Required("step_rad", "rad", Range::Any(), "height of the step at t_start_s").When("step"),
      s.step_rad...);
    v(Required("rate_rad_s", "rad/s", Range::Any(), "slope from t_start_s to t_end_s").When("ramp"),
      s.rate_rad_s...);
    v(Required("t_end_s", "s", Range::Positive(), "end of the ramp (> t_start_s)").When("ramp"),
      s.t_end_s...);
    v(Required("max_velocity_rad_s", "rad/s", Range::Positive(), "V: cruise velocity")
          .When("trapezoid"),
      s.max_velocity_rad_s...);
    v(Required("max_acceleration_rad_s2", "rad/s²", Range::Positive(),
               "A: acceleration and braking")
          .When("trapezoid"),
      s.max_acceleration_rad_s2...);
    v(Required("f0_hz", "Hz", Range::NonNegative(), "frequency at t = 0").When("chirp"),
      s.f0_hz...);
    v(Required("f1_hz", "Hz", Range::NonNegative(), "frequency at t = duration_s and after")
          .When("chirp"),
      s.f1_hz...);
  }

  template <typename To>
  [[nodiscard]] ReferenceTrajectory<To> Cast() const {
    ReferenceTrajectory<To> d = fields::CastFields<ReferenceTrajectory<To>>(*this);
    d.table = table;
    return d;
  }

 private:
  [[nodiscard]] ReferenceSample<R> MinimumJerkAt(R t_s) const {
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

  [[nodiscard]] ReferenceSample<R> TrapezoidAt(R t_s) const {
    const R d = goal_rad - start_rad;
    const R sign = d < R(0) ? R(-1) : R(1);
    const R dist = d * sign;
    if (!(dist > R(0)) || t_s <= t_start_s) return {start_rad, R(0), R(0)};
    const R a = max_acceleration_rad_s2;
    R v = max_velocity_rad_s;
    R t_acc = v / a;  // time to reach V [s]
    R t_cruise = R(0);
    if (dist < v * t_acc) {  // a triangle: V is never reached
      t_acc = math::Sqrt(dist / a);
      v = a * t_acc;
    } else {
      t_cruise = (dist - v * t_acc) / v;
    }
    const R tau = t_s - t_start_s;
    const R total = R(2) * t_acc + t_cruise;
    if (tau >= total) return {goal_rad, R(0), R(0)};
    if (tau < t_acc) {
      return {start_rad + sign * (a * tau * tau / R(2)), sign * (a * tau), sign * a};
    }
    if (tau < t_acc + t_cruise) {
      return {start_rad + sign * (a * t_acc * t_acc / R(2) + v * (tau - t_acc)), sign * v, R(0)};
    }
    const R left = total - tau;  // time to the goal [s]
    return {goal_rad - sign * (a * left * left / R(2)), sign * (a * left), -sign * a};
  }

  [[nodiscard]] ReferenceSample<R> ChirpAt(R t_s) const {
    const R two_pi = R(6.283185307179586);
    const R tau = t_s > R(0) ? t_s : R(0);
    const R k = (f1_hz - f0_hz) / duration_s;  // sweep rate [Hz/s]
    R phase, f, fdot;
    if (tau <= duration_s) {
      phase = two_pi * (f0_hz * tau + k * tau * tau / R(2));
      f = f0_hz + k * tau;
      fdot = k;
    } else {
      phase = two_pi * (f0_hz * duration_s + k * duration_s * duration_s / R(2) +
                        f1_hz * (tau - duration_s));
      f = f1_hz;
      fdot = R(0);
    }
    const R w = two_pi * f, wdot = two_pi * fdot;
    const R s = math::Sin(phase), c = math::Cos(phase);
    return {offset_rad + amplitude_rad * s, amplitude_rad * w * c,
            amplitude_rad * (wdot * c - w * w * s)};
  }

  // The rows' largest |x|, |v| and |segment slope of v|: exact for the
  // interpolants (each is extreme at a row or constant on a segment).
  [[nodiscard]] ReferenceBounds TableBounds() const {
    ReferenceBounds b{0.0, 0.0, 0.0};
    for (uint32_t i = 0; i < table.rows; ++i) {
      b.position_rad = std::fmax(b.position_rad, std::fabs(table.position_rad[i]));
      b.velocity_rad_s = std::fmax(b.velocity_rad_s, std::fabs(table.velocity_rad_s[i]));
      if (i + 1 < table.rows) {
        const double slope = (table.velocity_rad_s[i + 1] - table.velocity_rad_s[i]) /
                             (table.time_s[i + 1] - table.time_s[i]);
        b.acceleration_rad_s2 = std::fmax(b.acceleration_rad_s2, std::fabs(slope));
      }
    }
    return b;
  }
};

}  // namespace hil::model
