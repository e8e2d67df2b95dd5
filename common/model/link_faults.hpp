// Seeded faults of the link between firmware and plant (the scenario's
// [fault.bus] table) and of the plant's sensor ([fault.sensor]), and the
// drive's command supervision ([plant.supervision]).
//
// The fault stage is stateless and counter-based: the fate of the frame of
// direction d in period k is a pure function of (seed, d, k) (splitmix64 of
// the three), never of a random generator's position. So hil-sim, hil-plant
// over vcan0 and the MCU's SIL image decide the same fate for the same frame
// whatever order they ask in, and a run with faults repeats exactly.
//
// MCU-safe: no heap, no exceptions, no I/O.
#pragma once

#include <cmath>
#include <cstdint>

#include "common/model/fields.hpp"

namespace hil::model {

/// Which way a frame travels.
enum class LinkDirection : uint8_t {
  kState = 1,    ///< plant -> firmware
  kCommand = 2,  ///< firmware -> plant
};

/// [fault.bus]: what the fault stage does to the State and Command frames.
/// Shares are probabilities per frame, in [0, 1]; all zero = a healthy link.
struct BusFaultConfig {
  uint64_t seed = 1;
  double loss_share = 0.0;       ///< frames lost at random, each direction
  double burst_share = 0.0;      ///< share of bursts: blocks of burst_periods lost together
  uint32_t burst_periods = 1;    ///< length of one burst [periods], >= 1
  double outage_start_s = 0.0;   ///< start of a total outage (both directions) [s]
  double outage_s = 0.0;         ///< its length [s]; 0: none
  double duplicate_share = 0.0;  ///< frames delivered twice
  double corrupt_share = 0.0;    ///< frames delivered with one bit flipped (bits 0..63)
  double delay_s = 0.0;          ///< fixed extra delay of every Command [s]
  double jitter_s = 0.0;         ///< plus a uniform [0, jitter_s) per Command [s]
  double reorder_share = 0.0;    ///< frames held back and delivered after the next frame
                                 ///< of their direction (so they arrive out of order)

  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Optional;
    using fields::Range;
    constexpr Range kShare = Range::Closed(0.0, 1.0);
    v(Optional("seed", "", Range::Closed(0.0, 9007199254740992.0), "seed of every fate").Integer(),
      s.seed...);
    v(Optional("loss_share", "", kShare, "frames lost at random"), s.loss_share...);
    v(Optional("burst_share", "", kShare, "share of bursts of burst_periods lost"),
      s.burst_share...);
    v(Optional("burst_periods", "periods", Range::Closed(1.0, 1e6), "length of one burst")
          .Integer(),
      s.burst_periods...);
    v(Optional("outage_start_s", "s", Range::NonNegative(), "start of a total outage"),
      s.outage_start_s...);
    v(Optional("outage_s", "s", Range::NonNegative(), "its length; 0: none"), s.outage_s...);
    v(Optional("duplicate_share", "", kShare, "frames delivered twice"), s.duplicate_share...);
    v(Optional("corrupt_share", "", kShare, "frames with one bit flipped"), s.corrupt_share...);
    v(Optional("reorder_share", "", kShare, "frames delivered after the next one"),
      s.reorder_share...);
    v(Optional("delay_s", "s", Range::NonNegative(), "extra delay of every Command"), s.delay_s...);
    v(Optional("jitter_s", "s", Range::NonNegative(), "plus uniform [0, jitter_s) per Command"),
      s.jitter_s...);
  }

  [[nodiscard]] bool active() const {
    return loss_share > 0 || burst_share > 0 || outage_s > 0 || duplicate_share > 0 ||
           corrupt_share > 0 || delay_s > 0 || jitter_s > 0 || reorder_share > 0;
  }
};

/// What happens to one frame.
struct FrameFate {
  bool lost = false;       ///< never delivered
  bool corrupt = false;    ///< delivered with bit `flip_bit` of its 8 data bytes inverted
  uint8_t flip_bit = 0;    ///< 0..63 (bit n = bit n mod 8 of byte n / 8)
  bool duplicate = false;  ///< delivered twice
  bool reordered = false;  ///< held back, delivered after the next frame of its direction
  double delay_s = 0.0;    ///< extra delay [s] (Commands)
};

namespace internal {

constexpr uint64_t SplitMix64(uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Uniform in [0, 1) from (seed, direction, index, salt): 53 bits of a hash.
constexpr double UniformOf(uint64_t seed, LinkDirection d, uint64_t index, uint64_t salt) {
  const uint64_t h = SplitMix64(SplitMix64(seed ^ (static_cast<uint64_t>(d) << 56) ^ salt) ^
                                SplitMix64(index));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

enum Salt : uint64_t {
  kLoss = 11,
  kBurst = 12,
  kCorrupt = 13,
  kFlip = 14,
  kDup = 15,
  kJitter = 16,
  kReorder = 17,
  kNoiseA = 21,
  kNoiseB = 22,
  kDropout = 23
};

}  // namespace internal

/// The fate of the frame of direction d sent in period k (t_s = its time).
[[nodiscard]] constexpr FrameFate FateOf(const BusFaultConfig& c, LinkDirection d, uint64_t k,
                                         double t_s) {
  using internal::UniformOf;
  FrameFate f{};
  if (c.outage_s > 0 && t_s >= c.outage_start_s && t_s < c.outage_start_s + c.outage_s) {
    f.lost = true;
    return f;
  }
  const uint64_t block = k / (c.burst_periods ? c.burst_periods : 1);
  if (c.burst_share > 0 && UniformOf(c.seed, d, block, internal::kBurst) < c.burst_share) {
    f.lost = true;
    return f;
  }
  if (c.loss_share > 0 && UniformOf(c.seed, d, k, internal::kLoss) < c.loss_share) {
    f.lost = true;
    return f;
  }
  if (c.corrupt_share > 0 && UniformOf(c.seed, d, k, internal::kCorrupt) < c.corrupt_share) {
    f.corrupt = true;
    f.flip_bit = static_cast<uint8_t>(UniformOf(c.seed, d, k, internal::kFlip) * 64.0);
  }
  f.reordered =
      c.reorder_share > 0 && UniformOf(c.seed, d, k, internal::kReorder) < c.reorder_share;
  // A held-back frame is delivered once, late (not also duplicated).
  f.duplicate = !f.reordered && c.duplicate_share > 0 &&
                UniformOf(c.seed, d, k, internal::kDup) < c.duplicate_share;
  if (d == LinkDirection::kCommand) {
    f.delay_s = c.delay_s + c.jitter_s * UniformOf(c.seed, d, k, internal::kJitter);
  }
  return f;
}

/// The distribution of [fault.sensor]'s noise.
enum class NoiseShape : uint8_t {
  kGaussian = 0,  ///< normal, standard deviation σ (Box–Muller of two seeded draws)
  kUniform = 1,   ///< uniform on [−√3 σ, √3 σ) (standard deviation σ)
};

}  // namespace hil::model

template <>
struct hil::fields::EnumTable<hil::model::NoiseShape> {
  static constexpr const char* kType = "model::NoiseShape";
  static constexpr EnumName<model::NoiseShape> kNames[] = {
      {model::NoiseShape::kGaussian, "gaussian", "kGaussian"},
      {model::NoiseShape::kUniform, "uniform", "kUniform"},
  };
};

namespace hil::model {

/// Which [fault.sensor] kinds changed one period's reading (bit per kind).
enum SensorFaultBit : uint8_t {
  kSensorStuck = 1U << 0,
  kSensorSpike = 1U << 1,
  kSensorNan = 1U << 2,
  kSensorBias = 1U << 3,  ///< bias or drift
  kSensorNoise = 1U << 4,
  kSensorDropout = 1U << 5,
};

/// A window length that covers any run [s] (the default of the windows of
/// the kinds a magnitude switches on: bias, noise, dropouts).
inline constexpr double kWholeRunS = 1e12;

/// [fault.sensor]: what the plant's position sensor reports instead of the
/// truth. The State frame carries the faulty reading; the log keeps the truth.
/// Applied in this order: stuck (both readings frozen), bias + drift, noise
/// and the spike (the position reading), then dropouts and the NaN window
/// (both readings "not available"). Noise and dropouts are counter-based
/// like the bus stage: the draw of period k is a pure function of (seed, k),
/// so a run repeats exactly and every driver sees the same readings.
struct SensorFaultConfig {
  double stuck_from_s = 0.0;   ///< the reading freezes at its value here ...
  double stuck_s = 0.0;        ///< ... for this long [s]; 0: never
  double spike_at_s = -1.0;    ///< one period whose reading is off by spike_rad; < 0: none
  double spike_rad = 0.0;      ///< [rad]
  double nan_from_s = 0.0;     ///< the sensor has no valid reading (NaN) from here ...
  double nan_s = 0.0;          ///< ... for this long [s]; 0: never. The State says
                               ///< "not available"; the firmware must not step on it.
  uint64_t seed = 1;           ///< seed of the noise and the dropouts
  double bias_rad = 0.0;       ///< constant offset of the position reading [rad] ...
  double drift_rad_s = 0.0;    ///< ... plus drift·(t − bias_from_s) [rad/s]
  double bias_from_s = 0.0;    ///< [s] start of bias and drift
  double bias_s = kWholeRunS;  ///< [s] their length
  double noise_rad = 0.0;      ///< σ of the position reading's noise [rad]; 0: none
  NoiseShape noise_shape = NoiseShape::kGaussian;
  double noise_from_s = 0.0;      ///< [s]
  double noise_s = kWholeRunS;    ///< [s]
  double dropout_share = 0.0;     ///< share of blocks of dropout_periods with no reading
  uint32_t dropout_periods = 1;   ///< length of one dropout [periods], >= 1
  double dropout_from_s = 0.0;    ///< [s]
  double dropout_s = kWholeRunS;  ///< [s]

  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Optional;
    using fields::Range;
    constexpr Range kMagnitude = Range::Closed(-100.0, 100.0);
    const char* const kWhole = "the whole run";
    v(Optional("stuck_from_s", "s", Range::NonNegative(), "the reading freezes here"),
      s.stuck_from_s...);
    v(Optional("stuck_s", "s", Range::NonNegative(), "for this long; 0: never"), s.stuck_s...);
    v(Optional("spike_at_s", "s", Range::NonNegative(), "one reading off by spike_rad")
          .DefaultText("none"),
      s.spike_at_s...);
    v(Optional("spike_rad", "rad", kMagnitude, "the spike"), s.spike_rad...);
    v(Optional("nan_from_s", "s", Range::NonNegative(), "no valid reading from here"),
      s.nan_from_s...);
    v(Optional("nan_s", "s", Range::NonNegative(), "for this long; 0: never"), s.nan_s...);
    v(Optional("seed", "", Range::Closed(0.0, 9007199254740992.0),
               "seed of the noise and the dropouts")
          .Integer(),
      s.seed...);
    v(Optional("bias_rad", "rad", kMagnitude, "constant offset of the position reading"),
      s.bias_rad...);
    v(Optional("drift_rad_s", "rad/s", kMagnitude, "plus drift_rad_s * (t - bias_from_s)"),
      s.drift_rad_s...);
    v(Optional("bias_from_s", "s", Range::NonNegative(), "bias and drift from here"),
      s.bias_from_s...);
    v(Optional("bias_s", "s", Range::NonNegative(), "for this long").DefaultText(kWhole),
      s.bias_s...);
    v(Optional("noise_rad", "rad", Range::Closed(0.0, 100.0),
               "σ of seeded noise on the position reading; 0: none"),
      s.noise_rad...);
    v(Optional("noise_shape", "", Range::Any(), "gaussian (σ) or uniform (±√3 σ)"),
      s.noise_shape...);
    v(Optional("noise_from_s", "s", Range::NonNegative(), "noise from here"), s.noise_from_s...);
    v(Optional("noise_s", "s", Range::NonNegative(), "for this long").DefaultText(kWhole),
      s.noise_s...);
    v(Optional("dropout_share", "", Range::Closed(0.0, 1.0),
               "share of blocks of dropout_periods without a reading (NaN), seeded"),
      s.dropout_share...);
    v(Optional("dropout_periods", "periods", Range::Closed(1.0, 1e6), "length of one dropout")
          .Integer(),
      s.dropout_periods...);
    v(Optional("dropout_from_s", "s", Range::NonNegative(), "dropouts from here"),
      s.dropout_from_s...);
    v(Optional("dropout_s", "s", Range::NonNegative(), "for this long").DefaultText(kWhole),
      s.dropout_s...);
  }

  [[nodiscard]] bool active() const {
    return stuck_s > 0 || spike_at_s >= 0 || nan_s > 0 || bias_active() || noise_active() ||
           dropout_active();
  }
  [[nodiscard]] bool bias_active() const {
    return bias_s > 0 && (bias_rad != 0 || drift_rad_s != 0);
  }
  [[nodiscard]] bool noise_active() const { return noise_s > 0 && noise_rad > 0; }
  [[nodiscard]] bool dropout_active() const { return dropout_s > 0 && dropout_share > 0; }
};

/// Whether t lies in the window [from, from + length).
[[nodiscard]] constexpr bool InWindow(double t_s, double from_s, double length_s) {
  return length_s > 0 && t_s >= from_s && t_s < from_s + length_s;
}

/// The noise of period k [rad]: σ times a standard draw of the shape.
[[nodiscard]] inline double SensorNoiseOf(const SensorFaultConfig& c, uint64_t k) {
  using internal::UniformOf;
  const double u1 = UniformOf(c.seed, LinkDirection::kState, k, internal::kNoiseA);
  if (c.noise_shape == NoiseShape::kUniform) return c.noise_rad * 1.7320508075688772 * (2 * u1 - 1);
  const double u2 = UniformOf(c.seed, LinkDirection::kState, k, internal::kNoiseB);
  // 1 − u1 ∈ (0, 1]: the logarithm is finite.
  return c.noise_rad * std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(6.283185307179586 * u2);
}

/// Whether period k (at t_s) is in a dropout.
[[nodiscard]] constexpr bool SensorDropoutAt(const SensorFaultConfig& c, uint64_t k, double t_s) {
  if (!(c.dropout_share > 0) || !InWindow(t_s, c.dropout_from_s, c.dropout_s)) return false;
  const uint64_t block = k / (c.dropout_periods ? c.dropout_periods : 1);
  return internal::UniformOf(c.seed, LinkDirection::kState, block, internal::kDropout) <
         c.dropout_share;
}

/// How the drive reacts when its commands stop (moteus' timeout modes,
/// IEC 61800-5-2's STO and a damped stop).
enum class SupervisionReaction : uint8_t {
  kTorqueOff = 0,  ///< STO: u := 0, so τ = 0
  kDamping = 1,    ///< u := clamp(−damping · ẋ, ±max_torque), from the plant's own state
};

}  // namespace hil::model

template <>
struct hil::fields::EnumTable<hil::model::SupervisionReaction> {
  static constexpr const char* kType = "model::SupervisionReaction";
  static constexpr EnumName<model::SupervisionReaction> kNames[] = {
      {model::SupervisionReaction::kTorqueOff, "torque_off", "kTorqueOff"},
      {model::SupervisionReaction::kDamping, "damping", "kDamping"},
  };
};

namespace hil::model {

/// [plant.supervision]: the drive's command timeout.
struct SupervisionConfig {
  /// Periods in a row without a valid, fresh, bound Command before the
  /// reaction (the period whose Command is missing is the first).
  uint32_t timeout_periods = 3;
  SupervisionReaction reaction = SupervisionReaction::kTorqueOff;
  double damping_Nm_s_rad = 1.0;  ///< [N·m·s/rad], kDamping only
  double max_torque_Nm = 1.0;     ///< [N·m] bound of the damping torque
  /// Commands with |u| above this are rejected and counted, never applied [N·m].
  double command_limit_Nm = 1000.0;

  // [supervision]. Rule: max_torque_Nm <= [plant] torque_limit_Nm.
  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Optional;
    using fields::Range;
    v(Optional("timeout_periods", "periods", Range::Closed(1.0, 1000.0),
               "periods without a valid Command before the reaction")
          .Integer(),
      s.timeout_periods...);
    v(Optional("reaction", "", Range::Any(), "torque_off (STO) or damping"), s.reaction...);
    v(Optional("damping_Nm_s_rad", "N·m·s/rad", Range::NonNegative(),
               "damping of the damping reaction"),
      s.damping_Nm_s_rad...);
    v(Optional("max_torque_Nm", "N·m", Range::NonNegative(), "bound of the damping torque")
          .DefaultText("plant.torque_limit_Nm / 4"),
      s.max_torque_Nm...);
    v(Optional("command_limit_Nm", "N·m", Range::Positive(),
               "commands beyond ±this are rejected, counted")
          .DefaultText("10 * plant.torque_limit_Nm"),
      s.command_limit_Nm...);
  }
};

/// The torque the drive applies on its own in the safe reaction [N·m].
[[nodiscard]] inline double SafeReactionTorque(const SupervisionConfig& c, double velocity_rad_s) {
  if (c.reaction == SupervisionReaction::kTorqueOff) return 0.0;
  const double u = -c.damping_Nm_s_rad * velocity_rad_s;
  if (!(u == u)) return 0.0;  // NaN: torque off
  return u > c.max_torque_Nm ? c.max_torque_Nm : (u < -c.max_torque_Nm ? -c.max_torque_Nm : u);
}

}  // namespace hil::model
