// The firmware's periodic control task, the same code on Linux (hil-firmware)
// and on the STM32F405. Each period: read every frame waiting on the bus,
// validate it (decode: id, length, CRC over the data id, ranges; E2E rolling
// counter), keep the newest valid State, supervise it, step the control law
// and send the Command. Frames that fail validation are counted and never
// used. The task reaches the bus only through CanBus and never sees time
// except as the period index it is given: the platform owns the clock.
//
// Two ways to drive it:
//  - Lockstep (the plant owns time): ServiceLockstep() answers each new State
//    with exactly one controller step, and answers a repeated State (the
//    plant re-sending because our Command was lost) with the same Command,
//    without stepping again. The step index follows the State's counter, so
//    the run is deterministic and bit-identical to hil-sim.
//  - Real time (both on their own clocks): TickRealTime() once per period of
//    the platform's timer, on the newest State. With no new State the last
//    Command is held and flagged stale; after `stale_limit` such periods the
//    task enters its safe state. The platform also forces it after k
//    consecutive overruns (loop_timing.hpp).
//
// Safe state (real time): u = 0 is sent, flagged, and the controller is not
// stepped (its integrator would wind up against an actuator that is off). It
// is latched: the task leaves it only after `safe_recovery` consecutive
// periods that were on time and had a fresh State, then resumes stepping.
// A safe state entered because the controller was blind (no fresh State for
// `stale_limit` periods: the plant or the link stalled) ends with sight:
// after `stale_recovery` fresh States (default 1), so a stall of the plant's
// process costs the stall, not ten more periods of u = 0 after it.
//
// No heap, no exceptions, no blocking: every call returns within one pass
// over the frames already queued.
#pragma once

#include <cstdint>
#include <limits>

#include "common/protocol/e2e.hpp"
#include "common/protocol/messages.hpp"
#include "common/bus/can_bus.hpp"
#include "common/control/control_law.hpp"

namespace hil::app {

using bus::CanBus;
using control::ControlLaw;
using control::ControlLawConfig;
using control::ControlLawOutput;

struct ControlTaskConfig {
  ControlLawConfig law{};
  uint8_t node_id = 1;
  // Real time: periods without a fresh State before the safe state.
  uint32_t stale_limit = 5;
  // Real time: consecutive healthy periods (on time, fresh State) before the
  // safe state is left.
  uint32_t safe_recovery = 10;
  // Real time: fresh States before a safe state entered for staleness alone
  // is left.
  uint32_t stale_recovery = 1;
  // Send a FirmwareStatus heartbeat every this many periods (0: never).
  uint32_t status_every = 100;
  // E2E: the largest accepted counter step of State and RunControl frames
  // (2: one lost frame tolerated). The scenario's [e2e] max_counter_gap.
  uint8_t max_counter_gap = protocol::kDefaultMaxCounterGap;
  // The start this firmware waits for: its mode (kStop: either start) and
  // its control period (0: any). Any other RunControl frame before the start
  // (a forged or stray frame with a valid CRC, a plant of another setup) is
  // refused and counted, and never reaches the E2E counter check that the
  // real start is checked with.
  protocol::RunCommand expected_start = protocol::RunCommand::kStop;
  uint32_t expected_period_ns = 0;
};

struct TaskCounters {
  uint64_t steps = 0;             // controller steps taken
  uint64_t states_received = 0;   // new, valid States (also while safe)
  uint64_t commands_sent = 0;
  uint64_t send_failures = 0;     // Send() refused (queue full): counted, never retried
  uint64_t states_repeated = 0;   // lockstep re-sends answered with the held command
  uint64_t stale_periods = 0;     // real time: periods with no fresh State
  uint64_t safe_periods = 0;      // periods spent in the safe state
  uint64_t safe_entries = 0;      // times the safe state was entered
  uint64_t safe_exits = 0;        // times it was left after safe_recovery healthy periods
  uint64_t rejected_by_controller = 0;
  uint64_t readings_unavailable = 0;  // States whose sensor had no valid reading (NaN)
  uint64_t frames_ignored = 0;    // valid frames not meant for us (other ids)
  uint64_t state_conflicts = 0;   // a second, different State under a counter already used
  uint64_t stops_unbound = 0;     // RunControl stop/start frames with another run's nonce
  uint64_t starts_refused = 0;    // RunControl frames before the start that are not the start
                                  // expected (mode, period)
  protocol::E2eCounters state_e2e{};  // per-result counts for State frames
  protocol::E2eCounters control_e2e{};  // RunControl frames
};

// Optional per-step hook for the host (logging into a preallocated buffer).
class StepObserver {
 public:
  // Once per State answered: a law step (out), or a real-time period held in
  // the safe state without one (u = 0, θ̂ as it is). safe: the task's safe
  // state after it.
  virtual void OnStep(uint32_t step, const ControlLawOutput& out, bool safe) = 0;

 protected:
  ~StepObserver() = default;
};

template <typename S>
class ControlTask {
 public:
  ControlTask(const ControlTaskConfig& config, CanBus& bus)
      : config_(config), bus_(bus), law_(config.law) {
    law_.set_detail(false);  // θ̂ and the reference as doubles: only for an observer
  }

  void set_observer(StepObserver* o) {
    observer_ = o;
    law_.set_detail(o != nullptr);
  }

  // Reads and validates every queued frame. Non-blocking.
  void Poll() {
    protocol::CanFrame f{};
    while (bus_.Receive(f)) Dispatch(f);
  }

  // Lockstep: answer the newest State (if any) with one step. True if a
  // Command was sent this call.
  bool ServiceLockstep() {
    if (have_new_state_) {
      have_new_state_ = false;
      StepOn(latest_);
      return SendCommand();
    }
    if (repeat_pending_) {
      repeat_pending_ = false;
      ++counters_.states_repeated;
      return SendCommand();  // same counter, same u: the plant's E2E sees a repeat
    }
    return false;
  }

  // Real time: one period of the platform's timer.
  void TickRealTime(bool overran_last_period) {
    overrun_flag_ = overran_last_period;
    const bool fresh = have_new_state_;
    if (safe_) {
      healthy_periods_ = (fresh && !overran_last_period) ? healthy_periods_ + 1 : 0;
      if (healthy_periods_ >= recovery_needed_) {
        safe_ = false;
        ++counters_.safe_exits;
      }
    }
    if (fresh) {
      have_new_state_ = false;
      stale_count_ = 0;
      if (safe_) {
        HoldSafe(latest_);
      } else {
        StepOn(latest_);
      }
    } else {
      ++counters_.stale_periods;
      (void)state_checker_.NoNewData();
      counters_.state_e2e = state_checker_.counters();
      if (stale_count_ < config_.stale_limit) ++stale_count_;
      // Keep the reference clock moving with real time.
      ++step_;
      if (stale_count_ >= config_.stale_limit && !safe_) {
        EnterSafeState();
        recovery_needed_ = config_.stale_recovery;  // blind, not faulty: sight ends it
      }
    }
    (void)SendCommand();
    if (safe_) ++counters_.safe_periods;
    MaybeSendStatus();
  }

  // Real time, event-triggered: serve the fresh State at once, as the
  // sample of period `sample_step` (the platform derives it from the State's
  // receive stamp, so the reference follows the plant's clock even when the
  // plant published late or skipped a State). Otherwise as TickRealTime:
  // overruns are the platform's to count; only missing States (stale) lead
  // to the safe state.
  void ServeState(uint32_t sample_step) {
    step_ = sample_step;
    TickRealTime(false);
  }

  // The latency the law's compensation predicts over [s] (kMeasured).
  void SetLatencyEstimate(double latency_s) { law_.SetLatency(latency_s); }

  // Before the run starts: tell the plant we are listening (FirmwareStatus,
  // task state init). The platform calls it every ~100 ms while waiting.
  void AnnounceWaiting() { SendStatus(protocol::TaskState::kInit); }

  // Forces the safe state (u = 0) from the platform (e.g. k overruns).
  void EnterSafeState() {
    if (!safe_) ++counters_.safe_entries;
    safe_ = true;
    healthy_periods_ = 0;
    recovery_needed_ = config_.safe_recovery;
    command_u_Nm_ = 0.0;
    command_.u_raw = 0;
  }

  [[nodiscard]] bool started() const { return started_; }
  /// The last RunControl frame refused before the start (counters().starts_refused > 0).
  [[nodiscard]] const protocol::RunControlMsg& refused_start() const { return refused_start_; }
  [[nodiscard]] bool stop_requested() const { return stop_; }
  [[nodiscard]] protocol::RunCommand start_command() const { return start_command_; }
  [[nodiscard]] uint32_t announced_period_ns() const { return period_ns_; }
  [[nodiscard]] uint16_t run_nonce() const { return run_nonce_; }
  /// Lockstep: a conflicting State arrived (two different States under one
  /// counter): the two ends no longer agree on the run; the platform ends it
  /// with an E2E error, never exit 0.
  [[nodiscard]] bool e2e_fault() const { return e2e_fault_; }
  [[nodiscard]] bool safe() const { return safe_; }
  [[nodiscard]] uint32_t step() const { return step_; }
  [[nodiscard]] const TaskCounters& counters() const { return counters_; }
  [[nodiscard]] double last_command_Nm() const { return command_u_Nm_; }
  [[nodiscard]] uint32_t rejected_frames() const {
    return counters_.state_e2e.Rejected() + counters_.control_e2e.Rejected();
  }

 private:
  void Dispatch(const protocol::CanFrame& f) {
    if (protocol::NodeIdOf(f.id) != config_.node_id) {
      ++counters_.frames_ignored;
      return;
    }
    const uint8_t msg = protocol::MessageIdOf(f.id);
    if (msg == static_cast<uint8_t>(protocol::MessageId::kState)) {
      protocol::StateRawMsg s{};  // scaled in S at the step (StepOn)
      const protocol::DecodeStatus st = protocol::Decode(f, s);
      const protocol::E2eResult r = state_checker_.Check(st, f);
      counters_.state_e2e = state_checker_.counters();
      if (protocol::IsNewData(r)) {
        // Lockstep: the period this State samples. The plant's counter is
        // its step mod 16; a State the fault stage dropped is a period this
        // task never steps on, so the step index moves by the counter's step
        // (right while fewer than 16 States in a row are lost).
        ++counters_.states_received;
        if (have_any_state_) state_step_ += protocol::CounterDelta(latest_.counter, s.counter);
        have_any_state_ = true;
        latest_ = s;
        latest_digest_ = f.data[0];
        have_new_state_ = true;
        repeat_pending_ = false;
      } else if (r == protocol::E2eResult::kRepeated && steps_taken_ && !have_new_state_) {
        repeat_pending_ = true;
      } else if (r == protocol::E2eResult::kWrongSequence && have_any_state_ &&
                 s.counter == latest_.counter) {
        ++counters_.state_conflicts;
        if (start_command_ == protocol::RunCommand::kStartLockstep && started_) e2e_fault_ = true;
      }
    } else if (msg == static_cast<uint8_t>(protocol::MessageId::kRunControl)) {
      protocol::RunControlMsg rc{};
      const protocol::DecodeStatus st = protocol::Decode(f, rc);
      // Bound to this run: once started, only frames with the start's nonce
      // reach the counter check (a forged or stale frame cannot move it).
      if (st == protocol::DecodeStatus::kOk && started_ && rc.run_nonce != run_nonce_) {
        ++counters_.stops_unbound;
        return;
      }
      // Before it, only the start expected.
      if (st == protocol::DecodeStatus::kOk && !started_ && !IsExpectedStart(rc)) {
        ++counters_.starts_refused;
        refused_start_ = rc;
        return;
      }
      const protocol::E2eResult r = control_checker_.Check(st, f);
      counters_.control_e2e = control_checker_.counters();
      if (!protocol::IsNewData(r)) return;
      if (rc.command == protocol::RunCommand::kStop) {
        if (started_) stop_ = true;  // a stop before any start ends nothing
      } else if (!started_) {
        started_ = true;
        start_command_ = rc.command;
        period_ns_ = rc.period_ns;
        run_nonce_ = rc.run_nonce;
        // The run's States begin now: whatever came on the State id before
        // the start (a flood, a stray frame with a valid CRC) must neither
        // be stepped on nor set the counter the run's State 0 is checked
        // against (it shifted the lockstep step index: a silent divergence).
        state_checker_.Reset();
        have_new_state_ = false;
        have_any_state_ = false;
        repeat_pending_ = false;
        state_step_ = 0;
      }
    } else {
      ++counters_.frames_ignored;
    }
  }

  void StepOn(const protocol::StateRawMsg& s) {
    const bool lockstep = start_command_ == protocol::RunCommand::kStartLockstep;
    if (lockstep) step_ = state_step_;
    // "Not available" (the plant's sensor had no valid reading): the law is
    // not stepped on it; the task answers from its safe state, u = 0.
    const bool available = protocol::ReadingsAvailable(s);
    if (!available) ++counters_.readings_unavailable;
    const ControlLawOutput out = available ? StepLaw(s) : RejectedOutput();
    if (!lockstep) ++step_;
    steps_taken_ = true;
    ++counters_.steps;
    input_rejected_ = out.status != control::StepStatus::kOk;
    if (input_rejected_) {
      ++counters_.rejected_by_controller;
      EnterSafeState();
    } else {
      // Lockstep has no timing faults: a valid step ends the safe state.
      if (lockstep) safe_ = false;
      command_u_Nm_ = out.u_Nm;
      // u in S straight to the wire's integer (the value ToRaw gives on out.u_Nm).
      command_.u_raw = static_cast<int32_t>(math::ToScaled<S>(
          law_.last_u_Nm(), static_cast<int32_t>(protocol::kTorqueScale),
          protocol::kTorqueRawMin, protocol::kTorqueRawMax));
    }
    command_.echo_counter = s.counter;
    command_.state_digest = latest_digest_;
    command_.counter = protocol::NextCounter(command_.counter);
    if (observer_) observer_->OnStep(lockstep ? step_ : step_ - 1, out, safe_);
  }

  // One law step on the State's integers, straight to S (double: exactly
  // StateMsg's values).
  ControlLawOutput StepLaw(const protocol::StateRawMsg& s) {
    const control::Measurement<S> meas{
        math::FromScaled<S>(s.position_raw, static_cast<int32_t>(protocol::kPositionScale)),
        math::FromScaled<S>(s.velocity_raw, static_cast<int32_t>(protocol::kVelocityScale))};
    const ControlLawOutput out = law_.Compute(step_, meas);
    if (observer_) {
      for (int j = 0; j < 4; ++j) last_theta_hat_[j] = out.theta_hat[j];
    }
    return out;
  }

  [[nodiscard]] bool IsExpectedStart(const protocol::RunControlMsg& rc) const {
    if (rc.command == protocol::RunCommand::kStop) return false;
    if (config_.expected_start != protocol::RunCommand::kStop &&
        rc.command != config_.expected_start) {
      return false;
    }
    const uint32_t want = config_.expected_period_ns;  // ±1 ns: the same rate, rounded
    return want == 0 || (rc.period_ns + 1U >= want && rc.period_ns <= want + 1U);
  }

  // What the observer sees for a State the law was not stepped on: u = 0,
  // the estimates as they are (kept since the last step), no reference.
  ControlLawOutput RejectedOutput() const {
    constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
    return ControlLawOutput{0.0,
                            {last_theta_hat_[0], last_theta_hat_[1], last_theta_hat_[2],
                             last_theta_hat_[3]},
                            kNan,
                            kNan,
                            control::StepStatus::kRejectedInput};
  }

  // Safe state, real time: answer the State with u = 0 without stepping the
  // controller; the reference clock keeps moving with real time.
  void HoldSafe(const protocol::StateRawMsg& s) {
    ++step_;
    command_u_Nm_ = 0.0;
    command_.u_raw = 0;
    command_.echo_counter = s.counter;
    command_.state_digest = latest_digest_;
    command_.counter = protocol::NextCounter(command_.counter);
    if (observer_) observer_->OnStep(step_ - 1, RejectedOutput(), true);
  }

  bool SendCommand() {
    command_.flags = static_cast<uint8_t>(
        (safe_ ? protocol::kFwFlagSafeState : 0) |
        (stale_count_ > 0 ? protocol::kFwFlagStateStale : 0) |
        (input_rejected_ ? protocol::kFwFlagInputRejected : 0) |
        (overrun_flag_ ? protocol::kFwFlagOverrun : 0));
    protocol::CanFrame f{};
    if (protocol::Encode(command_, config_.node_id, f) == protocol::EncodeStatus::kBadNode) {
      return false;
    }
    if (!bus_.Send(f)) {
      ++counters_.send_failures;
      return false;
    }
    ++counters_.commands_sent;
    return true;
  }

  void MaybeSendStatus() {
    if (config_.status_every == 0 || ++status_tick_ < config_.status_every) return;
    status_tick_ = 0;
    SendStatus(safe_ ? protocol::TaskState::kSafe : protocol::TaskState::kRunning);
  }

  void SendStatus(protocol::TaskState state) {
    protocol::FirmwareStatusMsg st{};
    st.task_state = state;
    const uint32_t rej = rejected_frames();
    st.rejected_frames = static_cast<uint16_t>(rej > 0xFFFF ? 0xFFFF : rej);
    st.flags = command_.flags;
    st.counter = status_counter_;
    status_counter_ = protocol::NextCounter(status_counter_);
    protocol::CanFrame f{};
    if (protocol::Encode(st, config_.node_id, f) == protocol::EncodeStatus::kOk) {
      if (!bus_.Send(f)) ++counters_.send_failures;
    }
  }

  ControlTaskConfig config_;
  CanBus& bus_;
  ControlLaw<S> law_;
  StepObserver* observer_ = nullptr;
  protocol::E2eChecker state_checker_{protocol::E2eChecker::Config{config_.max_counter_gap}};
  protocol::E2eChecker control_checker_{protocol::E2eChecker::Config{config_.max_counter_gap}};
  protocol::StateRawMsg latest_{};
  protocol::CommandRawMsg command_{};  // U as its integer (math::ToScaled)
  double command_u_Nm_ = 0.0;          // the same u, unquantized [N·m]
  TaskCounters counters_{};
  uint32_t step_ = 0;        // period index of the next controller step
  uint32_t state_step_ = 0;  // lockstep: period index of the newest State
  uint32_t stale_count_ = 0;
  uint32_t healthy_periods_ = 0;
  uint32_t status_tick_ = 0;
  uint32_t period_ns_ = 0;
  uint8_t status_counter_ = 0;
  uint8_t latest_digest_ = 0;  // CRC byte of latest_: the Command's StateDigest
  uint16_t run_nonce_ = 0;     // from the start taken
  protocol::RunCommand start_command_ = protocol::RunCommand::kStartLockstep;
  bool have_new_state_ = false;
  bool have_any_state_ = false;
  bool repeat_pending_ = false;
  bool steps_taken_ = false;
  bool started_ = false;
  bool stop_ = false;
  bool safe_ = false;
  uint32_t recovery_needed_ = 10;  // healthy periods that end this safe state
  bool input_rejected_ = false;
  protocol::RunControlMsg refused_start_{};
  double last_theta_hat_[4] = {0, 0, 0, 0};  // observer only: θ̂ of the last law step
  bool overrun_flag_ = false;
  bool e2e_fault_ = false;
};

}  // namespace hil::app
