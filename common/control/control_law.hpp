// The control law the firmware task runs each period: one of SP-SD, Z00 or PD,
// evaluated against the reference trajectory at t = k·T_s. Selected at run
// time from the scenario's [controller] table, without heap or virtual calls.
//
// S is the controller's scalar (double, float, fixed point). The reference
// is computed in R = ReferenceScalar<S> (double on the host, float for float
// and fixed builds so the MCU never needs software double math in the loop;
// reference_sampler.hpp: a float sinusoid from an integer phase of the step),
// then converted to S. SP-SD runs SpsdController::StepAtPeriod: the period is
// the configured one, checked once.
#pragma once

#include <cstdint>
#include <type_traits>

#include "common/control/latency_predictor.hpp"
#include "common/control/pd_controller.hpp"
#include "common/control/reference_sampler.hpp"
#include "common/control/spsd_controller.hpp"
#include "common/control/z00_controller.hpp"

namespace hil::control {

template <typename S>
using ReferenceScalar = std::conditional_t<std::is_same_v<S, double>, double, float>;

// Everything the firmware knows: no plant parameters.
struct ControlLawConfig {
  control::ControllerKind kind = control::ControllerKind::kSpsd;
  control::SpsdConfig<double> spsd{};
  control::Z00Config<double> z00{};
  control::PdConfig<double> pd{};
  model::ReferenceTrajectory<double> reference{};
  double period_s = 1e-3;
  LatencyCompensation compensation = LatencyCompensation::kOff;
  double compensation_latency_s = 0.0;  // L [s]

  // What a scenario sets (period_s is the driver's: the scenario's rate or an
  // override). Only the selected law's table is read; the others keep their
  // value-initialised defaults.
  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    using fields::Optional;
    using fields::Range;
    v(fields::Required("kind", "", Range::Any(), "the law"), s.kind...);
    v(Optional("spsd", "", Range::Any(), "SP-SD").When(fields::KeyOf(ControllerKind::kSpsd)),
      s.spsd...);
    v(Optional("z00", "", Range::Any(), "Z00").When(fields::KeyOf(ControllerKind::kZ00)),
      s.z00...);
    v(Optional("pd", "", Range::Any(), "PD").When(fields::KeyOf(ControllerKind::kPd)), s.pd...);
    v(fields::Required("reference", "", Range::Any(), "x_d(t)"), s.reference...);
    v(Optional("compensation", "", Range::Any(), "latency compensation"), s.compensation...);
    v(Optional("compensation_latency_s", "s", Range::NonNegative(), "L"),
      s.compensation_latency_s...);
  }
};

struct ControlLawOutput {
  double u_Nm;
  double theta_hat[4];         // SP-SD θ̂ (Z00: [φ̂, 0, 0, 0]; PD: θ_nominal)
  double reference_rad;        // x_d(t_k)
  double reference_rad_s;      // ẋ_d(t_k)
  control::StepStatus status;
};

template <typename S>
class ControlLaw {
 public:
  using R = ReferenceScalar<S>;

  explicit ControlLaw(const ControlLawConfig& c)
      : kind_(c.kind),
        spsd_(c.spsd.Cast<S>()),
        z00_(c.z00.Cast<S>()),
        pd_(c.pd.Cast<S>()),
        reference_(c.reference, c.period_s, c.compensation != LatencyCompensation::kOff,
                   c.compensation_latency_s),
        period_s_(math::FromDouble<S>(c.period_s)),
        compensate_(c.compensation != LatencyCompensation::kOff),
        latency_r_(static_cast<R>(c.compensation_latency_s)) {
    spsd_.SetPeriod(c.period_s);
    predictor_.SetPeriod(c.period_s);
  }

  void Reset() {
    spsd_.Reset();
    z00_.Reset();
    predictor_.Reset();
  }

  // The latency the compensation uses from now on [s] (kMeasured: the
  // platform's estimate). No effect with compensation off.
  void SetLatency(double latency_s) {
    latency_r_ = static_cast<R>(latency_s);
    reference_.SetLatency(latency_s);
  }
  [[nodiscard]] bool compensating() const { return compensate_; }

  // One control period: the measurement sampled at t_k = step·T_s.
  [[nodiscard]] ControlLawOutput Compute(uint32_t step, double position_rad,
                                         double velocity_rad_s) {
    return Compute(step, control::Measurement<S>{math::FromDouble<S>(position_rad),
                                                 math::FromDouble<S>(velocity_rad_s)});
  }

  // The same, the measurement already in S (the control task decodes the
  // State's integers straight to S: no double arithmetic on the MCU).
  [[nodiscard]] ControlLawOutput Compute(uint32_t step, control::Measurement<S> meas) {
    const control::ReferenceSample<R> ref_r = reference_.At(step);  // at k·T_s (+ L)
    const control::ReferenceSample<S> ref{FromReference(ref_r.position_rad),
                                          FromReference(ref_r.velocity_rad_s),
                                          FromReference(ref_r.acceleration_rad_s2)};
    if (compensate_) meas = predictor_.Predict(step, meas, static_cast<S>(latency_r_));
    ControlLawOutput out;  // every member set below (no zeroing call per step)
    if (detail_) {
      out.reference_rad = static_cast<double>(ref_r.position_rad);
      out.reference_rad_s = static_cast<double>(ref_r.velocity_rad_s);
    } else {
      out.reference_rad = out.reference_rad_s = 0.0;
    }
    switch (kind_) {
      case control::ControllerKind::kSpsd:
        Fill(spsd_.StepAtPeriod(meas, ref), out);
        break;
      case control::ControllerKind::kPd:
        Fill(pd_.Step(meas, ref, period_s_), out);
        break;
      case control::ControllerKind::kZ00: {
        const auto z = z00_.Step(meas, ref, period_s_);
        last_u_ = z.u_Nm;
        out.u_Nm = math::ToDouble(z.u_Nm);
        out.theta_hat[0] = math::ToDouble(z.phi_hat);
        out.theta_hat[1] = out.theta_hat[2] = out.theta_hat[3] = 0.0;
        out.status = z.status;
        break;
      }
    }
    return out;
  }

  [[nodiscard]] control::ControllerKind kind() const { return kind_; }
  // Whether Compute fills the output's θ̂ and reference (doubles only a host
  // observer reads; on the MCU, without one, their soft-double conversions
  // are ~50 instructions a step). Off: they are 0. u and status always.
  void set_detail(bool full) { detail_ = full; }
  // The last Compute's u in S (out.u_Nm is its double) [N·m]: what the task
  // encodes, without a trip through double.
  [[nodiscard]] S last_u_Nm() const { return last_u_; }

 private:
  // R -> S without a trip through double where R is float (fixed point:
  // Fixed's float conversion, round to nearest as FromDouble; float: as is).
  static S FromReference(R v) {
    if constexpr (std::is_same_v<R, S>) {
      return v;
    } else if constexpr (std::is_same_v<R, float>) {
      return S(v);
    } else {
      return math::FromDouble<S>(v);
    }
  }

  [[gnu::always_inline]] void Fill(const control::SpsdOutput<S>& o, ControlLawOutput& out) {
    last_u_ = o.u_Nm;
    out.u_Nm = math::ToDouble(o.u_Nm);
    if (detail_) {
      for (int j = 0; j < 4; ++j) out.theta_hat[j] = math::ToDouble(o.theta_hat(j));
    } else {  // four stores (GCC makes a loop of them a memset call)
      out.theta_hat[0] = out.theta_hat[1] = out.theta_hat[2] = out.theta_hat[3] = 0.0;
    }
    out.status = o.status;
  }

  control::ControllerKind kind_;
  control::SpsdController<S> spsd_;
  control::Z00Controller<S> z00_;
  control::PdController<S> pd_;
  control::ReferenceSampler<R> reference_;
  S period_s_;
  bool compensate_;
  R latency_r_;  // L [s]
  control::KinematicPredictor<S> predictor_{};
  S last_u_{};  // [N·m]
  bool detail_ = true;
};

}  // namespace hil::control
