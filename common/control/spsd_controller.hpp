// SP-SD adaptive controller, paper eqs. (4)–(6), read as in
// docs/paper_notes.md:
//
//   X     = [ẍ_d, ẋ_d, tanh(β ẋ_d), g(x)]                    regressor
//   θ̂     = s_a(φ̂) = [σ_a1(φ̂_1) … σ_a4(φ̂_4)]                  bounded estimate
//   u     = −σ_1(K_1 x̄) − σ_2(K_2 ẋ̄) + X·θ̂                    computed input [N·m]
//   dφ̂/dt = −K_a Xᵀ (ẋ̄ + ε σ_1(K_1 x̄))                      adaptation (6b)
//
// Sampled-data implementation: u is computed from φ̂ at the start of the
// period, then φ̂ is advanced by one forward-Euler step of (6b) over dt.
// φ̂ is kept in math::Accumulator<S> (S itself for double/float; for a 32-bit
// fixed-point S, the 64-bit format with twice the fraction bits), because the
// per-period increments dt·k_a·X·(ẋ̄ + εσ_1) can be far below one LSB of S
// (Example 1 at 10 kHz: ~1e-7). The gains dt·k_a are formed in double once,
// for the period given to SetPeriod(), rather than from a rounded dt. The
// bound |u| ≤ M_1 + M_2 + ‖X‖·‖M_a‖ holds for every φ̂, so a wild φ̂ can never
// produce an unbounded command.
//
// Allocation-free, exception-free; S is double, float or the fixed-point type.
#pragma once

#include <Eigen/Core>
#include <array>
#include <type_traits>

#include "common/control/saturation.hpp"
#include "common/control/types.hpp"
#include "common/math/scalar_math.hpp"
#include "common/model/fields.hpp"
#include "common/model/restoring_force.hpp"

namespace hil::control {

template <typename S>
using Vec4 = Eigen::Matrix<S, 4, 1>;

/// The saturated PD part of SP-SD and PD: K_1, K_2, σ_1, σ_2.
template <typename V, typename... Self>
constexpr void SaturatedPdFields(V&& v, Self&... s) {
  using fields::Range;
  using fields::Required;
  v(Required("k1", "1/rad", Range::Positive(), "K_1: σ_1 argument gain"), s.k1...);
  v(Required("k2", "s/rad", Range::Positive(), "K_2: σ_2 argument gain"), s.k2...);
  v(Required("sigma1", "", Range::Any(), "σ_1: position term, bound M_1 > 0"), s.sigma1...);
  v(Required("sigma2", "", Range::Any(), "σ_2: velocity term, bound M_2 > 0"), s.sigma2...);
}

/// β and g of SP-SD and PD: known to the law, set from [controller].
template <typename V, typename... Self>
constexpr void KnownPlantFields(V&& v, Self&... s) {
  v(fields::FromParent("beta", "beta_s_rad", "s/rad", "β of the Coulomb model, known"), s.beta...);
  v(fields::FromParent("g", "restoring", "", "shape of g(x), known"), s.g...);
}

template <typename S>
struct SpsdConfig {
  S k1;                               // K_1 [1/rad]: σ_1 argument gain
  S k2;                               // K_2 [s/rad]: σ_2 argument gain
  Saturation<S> sigma1;               // position term, bound M_1 [N·m]
  Saturation<S> sigma2;               // velocity term, bound M_2 [N·m]
  std::array<Saturation<S>, 4> sigma_a;  // θ̂_j = σ_aj(φ̂_j), bounds of the estimates
  Vec4<S> k_a = Vec4<S>::Zero();      // diag(K_a): adaptation gains (zeroed: Eigen would not)
  S epsilon;                          // ε of (6b)
  S beta;                             // β of the Coulomb model [s/rad], known
  model::RestoringForce<S> g;         // shape of g(x), known
  Vec4<S> phi0 = Vec4<S>::Zero();     // φ̂(0)

  // [controller.spsd]; β and g are the [controller] table's (shared by the laws).
  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Range;
    using fields::Required;
    SaturatedPdFields(v, s...);
    v(Required("epsilon", "", Range::Positive(), "ε of the adaptation law (6b)"), s.epsilon...);
    v(Required("sigma_a", "", Range::Any(), "σ_aj: bounds of the 4 estimates (bound 0: off)"),
      s.sigma_a...);
    v(Required("k_a", "", Range::NonNegative(), "diag(K_a): the 4 adaptation gains"), s.k_a...);
    v(fields::Optional("phi0", "", Range::Any(), "φ̂(0): the 4 initial estimates"), s.phi0...);
    KnownPlantFields(v, s...);
  }

  template <typename To>
  [[nodiscard]] SpsdConfig<To> Cast() const {
    return fields::CastFields<SpsdConfig<To>>(*this);
  }
};

template <typename S>
struct SpsdOutput {
  S u_Nm;                      // computed input u
  Vec4<S> theta_hat;           // θ̂ used for u (before this period's update)
  Vec4<S> regressor;           // X
  S position_error_rad;        // x̄
  S velocity_error_rad_s;      // ẋ̄
  S position_term_Nm;          // σ_1(K_1 x̄)
  S velocity_term_Nm;          // σ_2(K_2 ẋ̄)
  StepStatus status;
};

// The regressor X(x, ẋ_d, ẍ_d) of eq. (5).
template <typename S>
[[nodiscard, gnu::always_inline]] inline Vec4<S> Regressor(const model::RestoringForce<S>& g,
                                                           S beta, S position_rad,
                                                           const ReferenceSample<S>& ref) {
  Vec4<S> x;  // element by element: Eigen's comma initializer is a call per element at -Os
  x(0) = ref.acceleration_rad_s2;
  x(1) = ref.velocity_rad_s;
  x(2) = math::Tanh(beta * ref.velocity_rad_s);
  x(3) = g(position_rad);
  return x;
}

// Xᵀθ̂. float: (p0 + p1) + (p2 + p3), written out, so the host (where Eigen
// sums a float 4-vector in SSE packets, (p0 + p2) + (p1 + p3)) and the
// Cortex-M4F (Eigen's scalar unrolling) add in the same order: the float law
// computes the same bits on both (lockstep PIL float = hil-sim float).
// Other scalars: Eigen's dot, as before (the host's double results unchanged).
template <typename S>
[[nodiscard, gnu::always_inline]] inline S Dot4(const Vec4<S>& a, const Vec4<S>& b) {
  if constexpr (std::is_same_v<S, float>) {
    return (a(0) * b(0) + a(1) * b(1)) + (a(2) * b(2) + a(3) * b(3));
  } else {
    return a.dot(b);
  }
}

template <typename S>
class SpsdController {
 public:
  using Config = SpsdConfig<S>;
  using Acc = math::Accumulator<S>;
  struct State {
    Eigen::Matrix<Acc, 4, 1> phi_hat;  // φ̂: unbounded internal estimate; θ̂ = s_a(φ̂)
  };

  explicit SpsdController(const Config& config) : config_(config) {
    tanh_only_ = config_.sigma1.shape == SaturationShape::kTanh &&
                 config_.sigma2.shape == SaturationShape::kTanh;
    for (const Saturation<S>& s : config_.sigma_a) {
      tanh_only_ = tanh_only_ && s.shape == SaturationShape::kTanh;
    }
    Reset();
    SetPeriod(math::ToDouble(math::FromDouble<S>(1e-3)));
  }

  void Reset() {
    for (int j = 0; j < 4; ++j) {
      state_.phi_hat(j) = math::MulAdd<S>(Acc{}, config_.phi0(j), math::FromDouble<S>(1.0));
    }
  }

  // Precomputes dt·k_a for the task's period [s] (call at configuration time:
  // on the MCU this is the only double arithmetic) and checks the period
  // once, as Step() checks its dt. Step() uses these gains when its dt is
  // this period, and forms dt·k_a in S otherwise; StepAtPeriod() always.
  void SetPeriod(double period_s) {
    period_ = math::FromDouble<S>(period_s);
    for (int j = 0; j < 4; ++j) {
      dt_ka_(j) = math::FromDouble<S>(period_s * math::ToDouble(config_.k_a(j)));
    }
    period_valid_ = math::IsFinite(period_) &&
                    !(period_ < math::FromDouble<S>(kMinPeriodS)) &&
                    !(math::FromDouble<S>(kMaxPeriodS) < period_);
  }

  // One period of dt_s [s]: every input checked (StepInputsValid), then (4)–(6).
  // Inline into its caller: at -Os the MCU otherwise pays a call and
  // SpsdOutput's copy per step.
  [[nodiscard, gnu::always_inline]] SpsdOutput<S> Step(const Measurement<S>& meas,
                                                       const ReferenceSample<S>& ref, S dt_s) {
    if (!StepInputsValid(meas, ref, dt_s)) return Rejected();
    const bool nominal = !(dt_s < period_) && !(period_ < dt_s);
    if (nominal) return Advance(meas, ref, dt_ka_);
    Vec4<S> gains;
    for (int j = 0; j < 4; ++j) gains(j) = dt_s * config_.k_a(j);
    return Advance(meas, ref, gains);
  }

  // One period of the length given to SetPeriod() (checked there, once):
  // what the control law runs each period, Step(meas, ref, period) without
  // re-checking the period. Float/double: the finiteness check is on the
  // errors x − x_d, ẋ − ẋ_d and on ẍ_d (three products instead of six: an
  // error is finite exactly when both its terms are and their difference
  // does not overflow; such an overflow is rejected too, Step() would take it).
  [[nodiscard, gnu::always_inline]] SpsdOutput<S> StepAtPeriod(const Measurement<S>& meas,
                                                               const ReferenceSample<S>& ref) {
    bool finite = true;
    if constexpr (std::is_floating_point_v<S>) {
      const S zero = 0;  // x·0 is NaN exactly for ±inf and NaN (types.hpp)
      const S any_nan = ((meas.position_rad - ref.position_rad) * zero +
                         (meas.velocity_rad_s - ref.velocity_rad_s) * zero) +
                        ref.acceleration_rad_s2 * zero;
      finite = any_nan == zero;
    } else {
      finite = math::IsFinite(meas.position_rad) && math::IsFinite(meas.velocity_rad_s) &&
               math::IsFinite(ref.position_rad) && math::IsFinite(ref.velocity_rad_s) &&
               math::IsFinite(ref.acceleration_rad_s2);
    }
    if (!period_valid_ || !finite) return Rejected();
    return Advance(meas, ref, dt_ka_);
  }

  // θ̂ = s_a(φ̂) now (the step computes the same inline).
  [[nodiscard]] Vec4<S> ThetaHat() const { return ThetaHatOf<false>(); }

  [[nodiscard]] const State& state() const { return state_; }
  [[nodiscard]] const Config& config() const { return config_; }

 private:
  // u of (4) and the forward-Euler step of (6b) with the gains dt·k_a, on
  // inputs already checked. Every member of the output is set (no zeroing
  // call per step).
  // The tanh-only step inline; any other shape through one call (flash: a
  // second inline copy of the step costs ~2 KiB on the MCU).
  [[nodiscard, gnu::always_inline]] SpsdOutput<S> Advance(const Measurement<S>& meas,
                                                          const ReferenceSample<S>& ref,
                                                          const Vec4<S>& gains) {
    return tanh_only_ ? AdvanceWith<true>(meas, ref, gains) : AdvanceAnyShape(meas, ref, gains);
  }
  [[nodiscard, gnu::noinline]] SpsdOutput<S> AdvanceAnyShape(const Measurement<S>& meas,
                                                             const ReferenceSample<S>& ref,
                                                             const Vec4<S>& gains) {
    return AdvanceWith<false>(meas, ref, gains);
  }

  // kTanhOnly: every σ of the configuration is M·tanh (the paper's choice;
  // decided once, in the constructor), so the step calls bound·Tanh without
  // testing six shapes per period. The same values as σ(s) either way.
  template <bool kTanhOnly>
  [[nodiscard, gnu::always_inline]] static S Sigma(const Saturation<S>& sigma, S s) {
    if constexpr (kTanhOnly) {
      return sigma.bound * math::Tanh(s);
    } else {
      return sigma(s);
    }
  }

  template <bool kTanhOnly>
  [[nodiscard, gnu::always_inline]] Vec4<S> ThetaHatOf() const {
    Vec4<S> t;
#pragma GCC unroll 4
    for (int j = 0; j < 4; ++j) {
      t(j) = Sigma<kTanhOnly>(config_.sigma_a[j], math::Narrow<S>(state_.phi_hat(j)));
    }
    return t;
  }

  template <bool kTanhOnly>
  [[nodiscard, gnu::always_inline]] SpsdOutput<S> AdvanceWith(const Measurement<S>& meas,
                                                              const ReferenceSample<S>& ref,
                                                              const Vec4<S>& gains) {
    SpsdOutput<S> out;
    out.position_error_rad = meas.position_rad - ref.position_rad;
    out.velocity_error_rad_s = meas.velocity_rad_s - ref.velocity_rad_s;
    out.regressor = Regressor(config_.g, config_.beta, meas.position_rad, ref);
    out.theta_hat = ThetaHatOf<kTanhOnly>();
    out.position_term_Nm = Sigma<kTanhOnly>(config_.sigma1, config_.k1 * out.position_error_rad);
    out.velocity_term_Nm = Sigma<kTanhOnly>(config_.sigma2, config_.k2 * out.velocity_error_rad_s);
    out.u_Nm = -out.position_term_Nm - out.velocity_term_Nm + Dot4(out.regressor, out.theta_hat);

    // (6b), forward Euler over this period.
    const S drive = out.velocity_error_rad_s + config_.epsilon * out.position_term_Nm;
#pragma GCC unroll 4
    for (int j = 0; j < 4; ++j) {
      state_.phi_hat(j) = math::MulAdd<S>(state_.phi_hat(j), -(gains(j) * out.regressor(j)), drive);
    }
    out.status = StepStatus::kOk;
    return out;
  }

  // No state touched, u = 0, θ̂ as it is (a call: the rare path).
  [[nodiscard, gnu::noinline]] SpsdOutput<S> Rejected() const {
    SpsdOutput<S> out;  // every member set
    out.u_Nm = math::FromDouble<S>(0.0);
    out.theta_hat = ThetaHat();
    out.regressor = Vec4<S>::Zero();
    out.position_error_rad = out.u_Nm;
    out.velocity_error_rad_s = out.u_Nm;
    out.position_term_Nm = out.u_Nm;
    out.velocity_term_Nm = out.u_Nm;
    out.status = StepStatus::kRejectedInput;
    return out;
  }

  Config config_;
  State state_;
  S period_{};
  Vec4<S> dt_ka_ = Vec4<S>::Zero();
  bool period_valid_ = false;  // period_ passes Step()'s dt check
  bool tanh_only_ = false;     // every σ is M·tanh
};

}  // namespace hil::control
