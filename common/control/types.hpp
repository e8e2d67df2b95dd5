// Inputs and status shared by every controller in common/control/.
#pragma once

#include <cstdint>
#include <type_traits>

#include "common/math/scalar_math.hpp"
#include "common/model/fields.hpp"
#include "common/model/reference_sample.hpp"

namespace hil::control {

// What the controller is told about the plant each period (from the bus).
template <typename S>
struct Measurement {
  S position_rad;
  S velocity_rad_s;
};

// Desired trajectory at the sampling instant (common/model/reference_sample.hpp).
using model::ReferenceSample;

enum class StepStatus : uint8_t {
  kOk = 0,
  // An input was NaN/Inf or dt was outside the accepted range: no state was
  // touched and u is 0. The task decides what to send (hold / safe state).
  kRejectedInput = 1,
};

// dt accepted by every Step(): 1 µs .. 50 ms. Wider than any rate the bench
// runs, narrow enough that a corrupted period never reaches the integrator.
inline constexpr double kMinPeriodS = 1e-6;
inline constexpr double kMaxPeriodS = 0.05;

enum class ControllerKind : uint8_t { kSpsd = 0, kZ00 = 1, kPd = 2 };

// Latency compensation of the law (control_law.hpp, latency_predictor.hpp).
enum class LatencyCompensation : uint8_t {
  kOff = 0,
  kFixed = 1,     // L = compensation_latency_s
  kMeasured = 2,  // L = the platform's running estimate (starts at compensation_latency_s)
};

}  // namespace hil::control

template <>
struct hil::fields::EnumTable<hil::control::ControllerKind> {
  static constexpr const char* kType = "control::ControllerKind";
  static constexpr EnumName<control::ControllerKind> kNames[] = {
      {control::ControllerKind::kSpsd, "spsd", "kSpsd"},
      {control::ControllerKind::kZ00, "z00", "kZ00"},
      {control::ControllerKind::kPd, "pd", "kPd"},
  };
};

template <>
struct hil::fields::EnumTable<hil::control::LatencyCompensation> {
  static constexpr const char* kType = "control::LatencyCompensation";
  static constexpr EnumName<control::LatencyCompensation> kNames[] = {
      {control::LatencyCompensation::kOff, "off", "kOff"},
      {control::LatencyCompensation::kFixed, "fixed", "kFixed"},
      {control::LatencyCompensation::kMeasured, "measured", "kMeasured"},
  };
};

namespace hil::control {

[[nodiscard]] inline const char* ToString(ControllerKind k) { return fields::KeyOf(k); }
[[nodiscard]] inline const char* ToString(LatencyCompensation c) { return fields::KeyOf(c); }

/// The guard every Step() applies first (PX4 style: a NaN from the bus never
/// reaches an integrator): finite measurement, reference and dt, and dt in
/// [kMinPeriodS, kMaxPeriodS]. False: the step is rejected, nothing touched.
template <typename S>
[[nodiscard, gnu::always_inline]] inline bool StepInputsValid(const Measurement<S>& m, const ReferenceSample<S>& r, S dt_s) {
  bool finite = true;
  if constexpr (std::is_floating_point_v<S>) {
    // x·0 is 0 for every finite x and NaN for ±inf and NaN, and a sum with a
    // NaN is NaN: one comparison instead of six isfinite (exact, no overflow).
    const S zero = 0;
    const S any_nan = ((m.position_rad * zero + m.velocity_rad_s * zero) +
                       (r.position_rad * zero + r.velocity_rad_s * zero)) +
                      (r.acceleration_rad_s2 * zero + dt_s * zero);
    finite = any_nan == zero;
  } else {
    finite = math::IsFinite(m.position_rad) && math::IsFinite(m.velocity_rad_s) &&
             math::IsFinite(r.position_rad) && math::IsFinite(r.velocity_rad_s) &&
             math::IsFinite(r.acceleration_rad_s2) && math::IsFinite(dt_s);
  }
  return finite && !(dt_s < math::FromDouble<S>(kMinPeriodS)) &&
         !(math::FromDouble<S>(kMaxPeriodS) < dt_s);
}

}  // namespace hil::control
