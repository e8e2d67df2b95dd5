// The reference trajectory x_d(t) sampled where the control law needs it:
// at t_k = k·T_s (+ L with latency compensation) for period index k, in the
// law's reference scalar R (double on the host's double law, float for the
// float and fixed-point laws, control_law.hpp).
//
//  - R = double, or any shape other than the sinusoid: x_d(t) of
//    model::ReferenceTrajectory<R> at t = R(k)·T_s + L, as before.
//  - R = float, sinusoid x_d = o + A·sin(ω t + φ): the phase is kept in
//    integers as a function of k alone (no state, nothing accumulates, the
//    same value after any reset): ω·T_s/2π turns per period as a 64-bit
//    binary fraction d, the offset (φ + ω·L)/2π turns as a 32-bit one, and
//    the phase of period k is the top 32 bits of k·d (mod 2^64) plus the
//    offset. sin and cos share one exact reduction
//    (math::portable::SinCosOfTurns). Against double, the phase is within
//    2^-32 turn + k·2^-64 turn (1.5e-9 rad over 2^32 periods), where float
//    time t = R(k)·T_s loses ω·ulp(t) (3.8e-6 rad at t = 100 s, ω = π/4):
//    more accurate, and cheaper on the Cortex-M4F (no float reduction of a
//    growing argument, no float time).
// The constants are formed in double once, at configuration (the MCU's only
// double arithmetic here); At() is integer and float arithmetic only, the
// same operations on the host and on the target (lockstep PIL float =
// hil-sim float).
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

#include "common/control/types.hpp"
#include "common/math/portable_float.hpp"
#include "common/model/reference.hpp"

namespace hil::control {

template <typename R>
class ReferenceSampler {
 public:
  // period_s: T_s [s]; latency_s: L [s], used only when compensating.
  ReferenceSampler(const model::ReferenceTrajectory<double>& reference, double period_s,
                   bool compensate, double latency_s)
      : reference_(reference.Cast<R>()),
        omega_rad_s_(reference.angular_frequency_rad_s),
        phase_rad_(reference.phase_rad),
        period_r_(static_cast<R>(period_s)),
        compensate_(compensate) {
    if constexpr (kIntegerPhase) {
      phase_ = reference.shape == model::ReferenceShape::kSinusoid;
      turns_per_step_q64_ = TurnsQ64(reference.angular_frequency_rad_s * period_s / kTwoPi);
      const R a = reference_.amplitude_rad, w = reference_.angular_frequency_rad_s;
      velocity_gain_ = a * w;    // the float law's A·ω, rounded as At() rounds it
      acceleration_gain_ = -a * w * w;  // −A·ω², likewise
    }
    SetLatency(latency_s);
  }

  // The latency the compensation shifts the reference by [s] (no effect
  // without compensation).
  void SetLatency(double latency_s) {
    latency_r_ = static_cast<R>(latency_s);
    if constexpr (kIntegerPhase) {
      const double shift_rad = compensate_ ? omega_rad_s_ * latency_s : 0.0;
      offset_q32_ = static_cast<uint32_t>(TurnsQ64((phase_rad_ + shift_rad) / kTwoPi) >> 32);
    }
  }

  // x_d, ẋ_d, ẍ_d at t_k = k·T_s (+ L).
  [[nodiscard, gnu::always_inline]] ReferenceSample<R> At(uint32_t step) const {
    if constexpr (kIntegerPhase) {
      if (phase_) {
        const auto turns =
            static_cast<uint32_t>((step * turns_per_step_q64_) >> 32) + offset_q32_;
        const math::portable::SinCos sc = math::portable::SinCosOfTurns(turns);
        return {reference_.offset_rad + reference_.amplitude_rad * sc.sin,
                velocity_gain_ * sc.cos, acceleration_gain_ * sc.sin};
      }
    }
    const R t = static_cast<R>(step) * period_r_ + (compensate_ ? latency_r_ : R{0});
    return reference_.At(t);
  }

 private:
  static constexpr bool kIntegerPhase = std::is_same_v<R, float>;
  static constexpr double kTwoPi = 6.283185307179586476925286766559;

  // frac(turns) · 2^64, truncated (error < 2^-64 turn): two exact 32-bit steps.
  // A non-finite turn count (never from a validated scenario) gives 0.
  static uint64_t TurnsQ64(double turns) {
    if (!std::isfinite(turns)) return 0;
    const double fraction = turns - std::floor(turns);          // [0, 1)
    const double high = std::floor(fraction * 4294967296.0);    // exact scaling by 2^32
    const double low = std::floor((fraction * 4294967296.0 - high) * 4294967296.0);
    return (static_cast<uint64_t>(high) << 32) | static_cast<uint64_t>(low);
  }

  model::ReferenceTrajectory<R> reference_;
  double omega_rad_s_;                                   // ω [rad/s], for the phase offset
  double phase_rad_;                                     // φ [rad]
  R period_r_;                                           // T_s [s]
  bool compensate_;
  R latency_r_{};                     // L [s]
  bool phase_ = false;                // the integer-phase sinusoid (R = float)
  uint64_t turns_per_step_q64_ = 0;   // frac(ω·T_s/2π) · 2^64 [turn]
  uint32_t offset_q32_ = 0;           // frac((φ + ω·L)/2π) · 2^32 [turn]
  R velocity_gain_{};                 // A·ω [rad/s]
  R acceleration_gain_{};             // −A·ω² [rad/s²]
};

}  // namespace hil::control
