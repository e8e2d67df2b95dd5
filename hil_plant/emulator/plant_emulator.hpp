// The plant emulator: ground truth of what the actuator did.
//
// Integrates eq. (1) over each control period with RK4 substeps. Commands are
// zero-order held and take effect at the time they are scheduled for (the
// sampling instant plus the command latency, or the measured arrival time in
// real-time mode); Δ switches exactly at the schedule's times (or as set by a
// live fault-injection override). A period is split at every such instant, so
// τ is constant over each integration segment.
//
// No heap: the pending-command queue has a fixed capacity.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "common/model/actuator_model.hpp"
#include "common/model/fault_schedule.hpp"
#include "common/model/link_faults.hpp"

namespace hil::plant {

// The plant's dynamics over one integration segment with τ held: eq. (1) by
// RK4 when PlantEmulatorConfig::dynamics is null (the MCU images, and every
// scenario without [plant.fmu]), or another model behind this interface (an
// FMI co-simulation FMU: hil_plant/fmu). Δ, saturation at T, the link and
// sensor faults and the drive's supervision stay in the emulator, outside it.
class PlantDynamics {
 public:
  virtual ~PlantDynamics() = default;
  // Advances `state` from t_s over duration_s [s] under τ [N·m]; false when
  // the model failed (the emulator stops integrating; the run ends failed).
  [[nodiscard]] virtual bool Integrate(model::PlantState& state, double tau_Nm, double t_s,
                                       double duration_s) = 0;
  // The model's state at t = 0 (the run starts from it).
  [[nodiscard]] virtual model::PlantState InitialState() const = 0;
};

struct PlantEmulatorConfig {
  model::PlantParams params{};
  model::PlantState initial{};
  model::FaultSchedule schedule = model::FaultSchedule::Healthy();
  double period_s = 1e-3;
  double max_substep_s = 2.5e-4;
  model::SensorFaultConfig sensor{};         // [fault.sensor]: what the State reports
  model::SupervisionConfig supervision{};    // [plant.supervision]: the drive's timeout
  model::BusFaultConfig bus_faults{};        // [fault.bus]: the seeded link fault stage
  uint8_t max_counter_gap = 2;               // [e2e]: largest accepted counter step
  PlantDynamics* dynamics = nullptr;         // [plant.fmu]; null: eq. (1) (not owned)
};

// What happened over one period [t_k, t_{k+1}).
struct PeriodRecord {
  uint64_t step;          // k
  double t_s;             // t_k
  model::PlantState start;  // state at t_k (what was sampled)
  double u_Nm;            // command in effect at the end of the period
  double tau_Nm;          // actuator output for it, eq. (3)
  double delta;           // Δ at the end of the period
  bool saturated;         // |Δ u| ≥ T for that command
  bool plant_safe;        // the drive's safe reaction (supervision) held this period
  uint8_t sensor_faults;  // model::SensorFaultBit of the [fault.sensor] kinds in State k
};

class PlantEmulator {
 public:
  static constexpr std::size_t kMaxPending = 64;

  explicit PlantEmulator(const PlantEmulatorConfig& config)
      : config_(config),
        state_(config.initial),
        bus_faults_(config.bus_faults),
        bus_faults_active_(bus_faults_.active()),
        sensor_faults_active_(config.sensor.active()) {}

  // t_k = k·T_s (a product, never an accumulated sum, so every process that
  // runs the same scenario computes the same instants).
  [[nodiscard]] double time_s() const { return TimeOf(step_); }
  [[nodiscard]] double TimeOf(uint64_t step) const {
    return static_cast<double>(step) * config_.period_s;
  }
  [[nodiscard]] uint64_t step() const { return step_; }
  [[nodiscard]] const model::PlantState& state() const { return state_; }
  [[nodiscard]] const PlantEmulatorConfig& config() const { return config_; }
  [[nodiscard]] double command_Nm() const { return u_Nm_; }
  // The plant's model failed (PlantDynamics::Integrate): the state is frozen
  // from then on and the run must end as failed.
  [[nodiscard]] bool dynamics_failed() const { return dynamics_failed_; }

  // The command u takes effect at apply_at_s (ZOH until the next one).
  // Returns false (and drops it) if the queue is full.
  [[nodiscard]] bool ScheduleCommand(double u_Nm, double apply_at_s) {
    if (pending_count_ == kMaxPending) return false;
    // Keep the queue sorted by time; equal times keep arrival order.
    std::size_t i = pending_count_;
    while (i > 0 && pending_[i - 1].at_s > apply_at_s) {
      pending_[i] = pending_[i - 1];
      --i;
    }
    pending_[i] = {u_Nm, apply_at_s};
    ++pending_count_;
    return true;
  }

  // Live fault injection: Δ = delta from the next segment on, until cleared.
  void SetDeltaOverride(double delta) {
    override_active_ = true;
    override_delta_ = delta;
  }
  void ClearDeltaOverride() { override_active_ = false; }
  [[nodiscard]] bool delta_override_active() const { return override_active_; }

  // Live fault injection: the fault stage drops State and Command frames at
  // random at `share` (seeded as [fault.bus]) from the next frame on, until
  // cleared (back to the scenario's [fault.bus] loss_share).
  void SetLinkLossOverride(double share) {
    bus_faults_.loss_share = share;
    loss_override_active_ = true;
    bus_faults_active_ = bus_faults_.active();
  }
  void ClearLinkLossOverride() {
    bus_faults_.loss_share = config_.bus_faults.loss_share;
    loss_override_active_ = false;
    bus_faults_active_ = bus_faults_.active();
  }
  [[nodiscard]] bool link_loss_override_active() const { return loss_override_active_; }
  // The fault stage in effect: [fault.bus] with the live override, if any.
  [[nodiscard]] const model::BusFaultConfig& bus_faults() const { return bus_faults_; }
  // bus_faults().active(), kept as the stage changes (asked several times a period).
  [[nodiscard]] bool bus_faults_active() const { return bus_faults_active_; }

  // Supervision: while on, the drive ignores the held command and applies its
  // safe reaction torque (computed from its own state at each period's start).
  void SetSafeReaction(bool on) { safe_reaction_ = on; }
  [[nodiscard]] bool safe_reaction() const { return safe_reaction_; }

  // What the position sensor reports now: the truth, unless a [fault.sensor]
  // fault is on (stuck at the value it had when the fault began, bias and
  // drift, seeded noise, a spike, a dropout or the NaN window). The kinds that
  // changed it are the period's PeriodRecord::sensor_faults.
  [[nodiscard]] model::PlantState SensedState() {
    model::PlantState s = state_;
    const model::SensorFaultConfig& f = config_.sensor;
    sensed_step_ = step_;
    sensed_bits_ = 0;
    if (!sensor_faults_active_) return s;
    const double t = time_s();
    uint8_t bits = 0;
    if (model::InWindow(t, f.stuck_from_s, f.stuck_s)) {
      if (!stuck_captured_) {
        stuck_value_ = state_;
        stuck_captured_ = true;
      }
      s = stuck_value_;
      bits |= model::kSensorStuck;
    }
    if (f.bias_active() && model::InWindow(t, f.bias_from_s, f.bias_s)) {
      s.position_rad += f.bias_rad + f.drift_rad_s * (t - f.bias_from_s);
      bits |= model::kSensorBias;
    }
    if (f.noise_active() && model::InWindow(t, f.noise_from_s, f.noise_s)) {
      s.position_rad += model::SensorNoiseOf(f, step_);
      bits |= model::kSensorNoise;
    }
    if (f.spike_at_s >= 0 && t >= f.spike_at_s && t < f.spike_at_s + config_.period_s) {
      s.position_rad += f.spike_rad;
      bits |= model::kSensorSpike;
    }
    const bool dropout = model::SensorDropoutAt(f, step_, t);
    if (dropout) bits |= model::kSensorDropout;
    if (model::InWindow(t, f.nan_from_s, f.nan_s)) bits |= model::kSensorNan;
    if (dropout || model::InWindow(t, f.nan_from_s, f.nan_s)) {
      // No valid reading: the State carries "not available" for both.
      s.position_rad = std::numeric_limits<double>::quiet_NaN();
      s.velocity_rad_s = std::numeric_limits<double>::quiet_NaN();
    }
    sensed_bits_ = bits;
    return s;
  }

  [[nodiscard]] double DeltaAt(double t_s) const {
    return override_active_ ? override_delta_ : config_.schedule.ValueAt(t_s);
  }

  // Integrates [t_k, t_{k+1}) and moves to k + 1.
  PeriodRecord AdvancePeriod() {
    const double t0 = time_s();
    const double t1 = TimeOf(step_ + 1);
    PeriodRecord rec{};
    rec.step = step_;
    rec.t_s = t0;
    rec.start = state_;
    double t = t0;
    double delta = DeltaAt(t0);
    const bool safe = safe_reaction_;
    const double safe_u = model::SafeReactionTorque(config_.supervision, state_.velocity_rad_s);
    while (t < t1) {
      ApplyDue(t);
      const double u = safe ? safe_u : u_Nm_;
      double next = override_active_ ? t1 : config_.schedule.NextSwitchIn(t, t1);
      if (pending_count_ > 0 && pending_[0].at_s > t && pending_[0].at_s < next) {
        next = pending_[0].at_s;
      }
      // A breakpoint within 1 ns of the period's end is the period's end.
      if (t1 - next < 1e-9) next = t1;
      delta = DeltaAt(t);
      const double tau = model::ActuatorOutput(delta, u, config_.params.torque_limit_Nm);
      Integrate(tau, t, next - t);
      t = next;
    }
    ++step_;
    // Report the command and Δ of the period's last segment.
    const double u_end = safe ? safe_u : u_Nm_;
    rec.u_Nm = u_end;
    rec.delta = delta;
    rec.tau_Nm = model::ActuatorOutput(delta, u_end, config_.params.torque_limit_Nm);
    rec.saturated = model::IsSaturated(delta, u_end, config_.params.torque_limit_Nm);
    rec.plant_safe = safe;
    rec.sensor_faults = sensed_step_ == rec.step ? sensed_bits_ : 0;
    return rec;
  }

 private:
  struct Pending {
    double u_Nm;
    double at_s;
  };

  void Integrate(double tau_Nm, double t_s, double duration_s) {
    if (config_.dynamics == nullptr) {
      state_ = model::IntegrateSegment(config_.params, state_, tau_Nm, duration_s,
                                       config_.max_substep_s);
    } else if (!dynamics_failed_ && duration_s > 0.0) {
      dynamics_failed_ = !config_.dynamics->Integrate(state_, tau_Nm, t_s, duration_s);
    }
  }

  // Applies every queued command due at or before t (+1 ns).
  void ApplyDue(double t_s) {
    std::size_t n = 0;
    while (n < pending_count_ && pending_[n].at_s <= t_s + 1e-9) {
      u_Nm_ = pending_[n].u_Nm;
      ++n;
    }
    if (n == 0) return;
    for (std::size_t i = n; i < pending_count_; ++i) pending_[i - n] = pending_[i];
    pending_count_ -= n;
  }

  PlantEmulatorConfig config_;
  model::PlantState state_;
  uint64_t step_ = 0;
  double u_Nm_ = 0.0;
  std::array<Pending, kMaxPending> pending_{};
  std::size_t pending_count_ = 0;
  bool override_active_ = false;
  double override_delta_ = 1.0;
  model::BusFaultConfig bus_faults_;
  bool bus_faults_active_ = false;  // bus_faults_.active()
  bool loss_override_active_ = false;
  bool safe_reaction_ = false;
  bool dynamics_failed_ = false;
  bool sensor_faults_active_ = false;  // config_.sensor.active()
  bool stuck_captured_ = false;
  model::PlantState stuck_value_{};
  uint64_t sensed_step_ = UINT64_MAX;  // the step SensedState last read
  uint8_t sensed_bits_ = 0;            // the fault kinds of that reading
};

}  // namespace hil::plant
