#include "hil_plant/process/plant_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/host/linux_clock.hpp"
#include "common/protocol/messages.hpp"

namespace hil::plant {

const char* ToString(PlantRunStatus s) {
  switch (s) {
    case PlantRunStatus::kRunning: return "running";
    case PlantRunStatus::kOk: return "ok";
    case PlantRunStatus::kStartTimeout: return "firmware never answered (start timeout)";
    case PlantRunStatus::kPeerTimeout: return "firmware went silent (peer timeout)";
    case PlantRunStatus::kInterrupted: return "interrupted";
    case PlantRunStatus::kPlantModelFailed: return "the plant's FMU failed";
    case PlantRunStatus::kVersionMismatch:
      return "the firmware speaks another protocol version (see FirmwareStatus)";
    case PlantRunStatus::kE2eDivergence:
      return "E2E error: the firmware's answer to the current State was refused "
             "(wrong sequence): the two ends no longer agree (see metrics.json e2e)";
  }
  return "?";
}

PlantNode::PlantNode(const config::Scenario& scenario, const PlantNodeOptions& options,
                     bus::CanBus& bus, RunRecorder& recorder)
    : o_(options),
      bus_(bus),
      recorder_(recorder),
      node_(static_cast<uint8_t>(options.node_id)),
      n_(PeriodCount(options.sim)),
      period_ns_(std::llround(1e9 / options.sim.control_rate_hz)),
      plant_(PlantConfigFor(scenario, 1.0 / options.sim.control_rate_hz, options.sim.dynamics),
             node_, options.sim.command_latency_s),
      progress_("hil-plant", options.quiet, 0.0),
      period_latency_s_(std::nan("")),
      nonce_(options.run_nonce) {
  if (!o_.lockstep) {
    latencies_.reserve(static_cast<std::size_t>(n_) + 16);
    effective_.reserve(static_cast<std::size_t>(n_) + 16);
    wake_latencies_.reserve(static_cast<std::size_t>(n_) + 16);
  }
}

namespace {

// p50/p99/p99.9/max of `v` (sorted in place) [s].
void Quantiles(std::vector<double>& v, uint64_t& n, double& p50, double& p99, double& p999,
               double& max) {
  if (v.empty()) return;
  std::sort(v.begin(), v.end());
  const auto q = [&v](double p) {
    return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
  };
  n = v.size();
  p50 = q(0.5);
  p99 = q(0.99);
  p999 = q(0.999);
  max = v.back();
}

}  // namespace

void PlantNode::Send(const protocol::CanFrame& f) {
  if (!bus_.Send(f)) ++own_.send_failures;
}

void PlantNode::SendState() {
  if (o_.lockstep) {
    // Through the seeded fault stage: 0, 1 or 2 copies (LockstepPlant).
    const StateOut out = plant_.StateFrames();
    for (int i = 0; i < out.copies; ++i) Send(out.frame);
    own_.states_sent += out.copies;  // frames on the bus (the record's count)
    if (out.has_late) {
      Send(out.late);
      ++own_.states_sent;
    }
    return;
  } else {
    // Real time: +1 per State sent, so that periods the plant integrated
    // without publishing (it woke late) do not look like lost frames to the
    // firmware's E2E check. The last 16 stay answerable (binding).
    const uint64_t index = state_frames_++;
    const uint8_t c = protocol::CounterOf(index);
    protocol::CanFrame f = StateFrameOf(plant_.emulator(), node_, c);
    plant_.port().NoteStateSent(c, f.data[0], false);
    // The seeded fault stage, real time: the fate of the index-th State.
    const model::BusFaultConfig& bf = plant_.emulator().bus_faults();
    const model::FrameFate fate =
        bf.active() ? model::FateOf(bf, model::LinkDirection::kState, index,
                                    plant_.emulator().time_s())
                    : model::FrameFate{};
    if (fate.lost) {
      ++own_.states_lost_by_stage;
      has_held_state_ = false;  // a held-back State is lost with its successor
      return;
    }
    if (fate.corrupt) LockstepPlant::FlipBit(f, fate.flip_bit);
    if (fate.reordered && !has_held_state_) {
      // Held back (one at a time): it follows the next State, if that one
      // goes out intact; else it is lost with it.
      held_state_ = f;
      has_held_state_ = true;
      ++own_.states_reordered_by_stage;
      return;
    }
    Send(f);
    if (fate.duplicate) {
      Send(f);
      ++own_.states_sent;
    }
    if (has_held_state_) {
      if (!fate.corrupt) {
        Send(held_state_);
        ++own_.states_sent;
      }
      has_held_state_ = false;
    }
  }
  ++own_.states_sent;
}

void PlantNode::SendRunControl(protocol::RunCommand cmd) {
  protocol::CanFrame f{};
  (void)protocol::Encode(
      protocol::RunControlMsg{cmd, static_cast<uint32_t>(period_ns_), run_control_counter_,
                              nonce_},
      node_, f);
  run_control_counter_ = protocol::NextCounter(run_control_counter_);
  Send(f);
}

void PlantNode::SendPlantStatus(bool saturated) {
  const PlantNodeStats st = stats();
  protocol::PlantStatusMsg m{};
  m.mode = o_.lockstep ? protocol::PlantMode::kLockstep : protocol::PlantMode::kRealTime;
  m.step = static_cast<uint32_t>(plant_.emulator().step());
  const uint64_t rejected = st.command_e2e.Rejected() + st.fault_e2e.Rejected() + st.unknown_ids;
  m.flags = static_cast<uint8_t>(
      (saturated ? protocol::kPlantFlagActuatorSaturated : 0) |
      (plant_.emulator().delta_override_active() ? protocol::kPlantFlagDeltaOverride : 0) |
      (rejected > 0 ? protocol::kPlantFlagE2eErrors : 0) |
      (plant_.emulator().safe_reaction() ? protocol::kPlantFlagCommandTimeout : 0));
  m.counter = status_counter_;
  status_counter_ = protocol::NextCounter(status_counter_);
  protocol::CanFrame f{};
  (void)protocol::Encode(m, node_, f);
  Send(f);
}

void PlantNode::Finish(PlantRunStatus s) {
  if (done()) return;
  status_ = s;
  phase_ = Phase::kDone;
  if (s == PlantRunStatus::kOk) {
    for (int i = 0; i < kStopFrames; ++i) SendRunControl(protocol::RunCommand::kStop);
  }
  Quantiles(latencies_, own_.latency_samples, own_.latency_p50_s, own_.latency_p99_s,
            own_.latency_p999_s, own_.latency_max_s);
  Quantiles(effective_, own_.effective_samples, own_.effective_p50_s, own_.effective_p99_s,
            own_.effective_p999_s, own_.effective_max_s);
  Quantiles(wake_latencies_, own_.wake_samples, own_.wake_p50_s, own_.wake_p99_s,
            own_.wake_p999_s, own_.wake_max_s);
}

void PlantNode::AcceptRealTime(const protocol::CanFrame& frame) {
  // The seeded fault stage, real time: the fate of the bound Command received
  // in the plant's current period.
  protocol::CanFrame f = frame;
  model::FrameFate fate{};
  const model::BusFaultConfig& bf = plant_.emulator().bus_faults();
  if (bf.active() && phase_ == Phase::kRunning && plant_.IsBoundCommand(f)) {
    fate = model::FateOf(bf, model::LinkDirection::kCommand, plant_.emulator().step(),
                         plant_.emulator().time_s());
    if (fate.lost) return;
    if (fate.corrupt) LockstepPlant::FlipBit(f, fate.flip_bit);
    if (fate.reordered && !has_held_command_) {
      // Held back: offered after the next bound Command (out of order).
      held_command_ = f;
      has_held_command_ = true;
      ++own_.commands_reordered_by_stage;
      return;
    }
  }
  protocol::CommandMsg c{};
  const bool accepted = plant_.port().Accept(f, plant_.emulator(), c);
  if (fate.duplicate) {
    protocol::CommandMsg again{};
    (void)plant_.port().Accept(f, plant_.emulator(), again);  // a repeat: never applied twice
  }
  if (accepted) {
    plant_.port().ForgetUpTo(c.echo_counter);
    ApplyRealTime(f, c, fate.delay_s);
  }
  if (has_held_command_ && accepted) {
    // The held-back Command now arrives after its successor: it answers a
    // State already answered (or older), so the port refuses it (stale).
    has_held_command_ = false;
    protocol::CommandMsg late{};
    (void)plant_.port().Accept(held_command_, plant_.emulator(), late);
  }
}

void PlantNode::ApplyRealTime(const protocol::CanFrame& f, const protocol::CommandMsg& c,
                              double delay_s) {
  if (phase_ != Phase::kRunning) return;  // a Command before the start answers nothing
  const int64_t rx_ns = f.rx_timestamp_ns
                            ? static_cast<int64_t>(f.rx_timestamp_ns) - realtime_offset_ns_
                            : host::MonotonicNs();
  // Applied at its receive time, clamped into the period about to be integrated, plus the
  // fault stage's delay and the injected hold (--latency): the emulator's queue holds it.
  const double at_s = std::max(plant_.emulator().time_s(),
                               static_cast<double>(rx_ns - t0_ns_) * 1e-9) +
                      delay_s + o_.hold_s;
  (void)plant_.emulator().ScheduleCommand(c.u_Nm, at_s);
  fresh_command_ = true;
  // The answer to the newest State, before the next one is due: on time.
  if (state_frames_ > 0 && c.echo_counter == protocol::CounterOf(state_frames_ - 1)) {
    answered_in_period_ = true;
  }
  const double lat =
      static_cast<double>(rx_ns - state_sent_ns_[c.echo_counter % protocol::kCounterModulus]) *
      1e-9;
  if (lat >= 0 && latencies_.size() < latencies_.capacity()) latencies_.push_back(lat);
  const double age_s =
      at_s - static_cast<double>(state_sampled_ns_[c.echo_counter % protocol::kCounterModulus] -
                                 t0_ns_) * 1e-9;
  if (lat >= 0 && effective_.size() < effective_.capacity()) effective_.push_back(age_s);
  period_latency_s_ = lat;
  ++own_.commands_applied;
  last_command_ns_ = rx_ns;
}

void PlantNode::NoteRecord(const PeriodRecord& rec, bool fresh) {
  if (fresh) own_.last_command_step = static_cast<int64_t>(rec.step);
  if (rec.plant_safe && own_.first_safe_step < 0) own_.first_safe_step = static_cast<int64_t>(rec.step);
}

// Lockstep, the firmware gone: the drive does what it would on its own
// clock. A few more periods with no Command, under supervision (held, then
// the safe reaction after timeout_periods), logged, before the run ends as
// a peer timeout.
void PlantNode::SuperviseAfterPeerLoss() {
  const uint64_t extra = plant_.emulator().config().supervision.timeout_periods + 10U;
  for (uint64_t i = 0; i < extra && plant_.step() < n_; ++i) {
    const PeriodRecord rec = plant_.Advance();
    recorder_.Record(rec, plant_.command_Nm(), nullptr, std::nan(""));
    NoteRecord(rec, false);
    ++own_.periods;
  }
}

void PlantNode::Poll() {
  protocol::CanFrame f{};
  while (bus_.Receive(f)) {
    if (o_.lockstep) {
      (void)plant_.Offer(f);
    } else {
      AcceptRealTime(f);
    }
  }
}

void PlantNode::ServiceStart(bool /*waited_out*/, int64_t now_ns) {
  if (phase_ != Phase::kHello) return;
  if (hello_began_ns_ == 0) hello_began_ns_ = now_ns;
  const PlantPortCounters& pc = plant_.port_counters();
  if (!pc.firmware_seen) {
    if (now_ns - hello_began_ns_ > static_cast<int64_t>(o_.start_timeout_s * 1e9)) {
      Finish(PlantRunStatus::kStartTimeout);
    }
    return;
  }
  if (pc.firmware_protocol_version != protocol::kProtocolVersion) {
    if (!o_.quiet) {
      std::fprintf(stderr, "hil-plant: the firmware speaks protocol version %u, this plant %u\n",
                   pc.firmware_protocol_version, protocol::kProtocolVersion);
    }
    Finish(PlantRunStatus::kVersionMismatch);
    return;
  }
  phase_ = Phase::kRunning;
  waits_ = 0;
  if (o_.lockstep) {
    SendRunControl(protocol::RunCommand::kStartLockstep);
    SendState();
    ServiceLockstep(false);  // State 0 may be decided by the fault stage already
    return;
  }
  // Real time starts with the start frame: t = 0 is this instant on our
  // clock, and the firmware starts its own on receiving it. The plant holds
  // u = 0 until the first Command arrives.
  realtime_offset_ns_ = host::RealtimeMinusMonotonicNs();
  SendRunControl(protocol::RunCommand::kStartRealTime);
  t0_ns_ = host::MonotonicNs();
  state_sent_ns_[0] = t0_ns_;
  state_sampled_ns_[0] = t0_ns_;
  last_command_ns_ = t0_ns_;
  SendState();
}

void PlantNode::ServiceLockstep(bool waited_out) {
  if (phase_ != Phase::kRunning) return;
  if (plant_.bound_commands_rejected() > 0) {
    Finish(PlantRunStatus::kE2eDivergence);
    return;
  }
  if (plant_.ready()) {
    // Answered, or decided by the fault stage (no answer can come): advance,
    // and go on at once while the next period is decided too (no waiting
    // for a frame that was never sent).
    while (plant_.ready()) {
      const bool fresh = plant_.answered();
      const PeriodRecord rec = plant_.Advance();
      if (plant_.emulator().dynamics_failed()) {
        Finish(PlantRunStatus::kPlantModelFailed);
        return;
      }
      recorder_.Record(rec, plant_.command_Nm(), nullptr, std::nan(""));
      NoteRecord(rec, fresh);
      ++own_.periods;
      if (rec.step % kPlantStatusEvery == kPlantStatusEvery - 1) SendPlantStatus(rec.saturated);
      progress_.Show(plant_.step(), n_, "lockstep");
      if (plant_.step() >= n_) {
        Finish(PlantRunStatus::kOk);
        return;
      }
      waits_ = 0;
      SendState();
    }
    return;
  }
  if (!waited_out) return;
  // No clock reads on the fast path (each is a system call under UML): time
  // is counted in unanswered waits of wait_slice_s each.
  const bool first = plant_.step() == 0;
  const double limit_s = first ? o_.start_timeout_s : o_.peer_timeout_s;
  if (++waits_ > static_cast<int64_t>(limit_s / o_.wait_slice_s) + 1) {
    if (!first) SuperviseAfterPeerLoss();
    Finish(first ? PlantRunStatus::kStartTimeout : PlantRunStatus::kPeerTimeout);
    return;
  }
  // Our State or its Command was lost (or the firmware is slow): send the
  // same State again; the firmware answers a repeat with the same Command.
  // Until the first answer, repeat the start too.
  if (first) SendRunControl(protocol::RunCommand::kStartLockstep);
  SendState();
  ++own_.states_resent;
}

int64_t PlantNode::next_tick_ns() const {
  return t0_ns_ + static_cast<int64_t>(plant_.emulator().step() + 1) * period_ns_;
}

void PlantNode::TickRealTime(int64_t now_ns) {
  if (phase_ != Phase::kRunning) return;
  if (now_ns - next_tick_ns() > period_ns_) ++own_.plant_overruns;
  if (wake_latencies_.size() < wake_latencies_.capacity()) {
    wake_latencies_.push_back(static_cast<double>(now_ns - next_tick_ns()) * 1e-9);
  }
  // Integrate every period the wall clock has passed (the plant is physics:
  // it never skips time), then publish the newest state.
  const uint64_t elapsed = static_cast<uint64_t>((now_ns - t0_ns_) / period_ns_);
  const uint64_t target =
      std::min<uint64_t>(n_, std::max<uint64_t>(elapsed, plant_.emulator().step() + 1));
  if (target > plant_.emulator().step() + 1) ++own_.late_ticks_integrated;
  const model::SupervisionConfig& sup = plant_.emulator().config().supervision;
  bool published = true;  // the first period integrated is the one our last State opened
  while (plant_.emulator().step() < target) {
    // Supervision: a period whose State went out and got no bound, fresh
    // Command counts toward the drive's timeout; at timeout_periods in a row,
    // the safe reaction. The periods a late wake integrates after the first
    // had no State of theirs (this process was not running): when the first
    // was answered, the controller is alive and could not answer States never
    // sent, so they do not count; when it was not, the count runs on through
    // them, as on a clock (a dead firmware is timed out within N periods).
    const bool fresh = fresh_command_;
    fresh_command_ = false;
    if (published && own_.periods > 0) {
      // Overrun, as the plant sees it: the State it published for this period
      // got no answer before the next was due (late, lost or never sent).
      ++own_.states_in_period;
      if (!answered_in_period_) ++own_.states_unanswered_in_period;
    }
    answered_in_period_ = false;
    if (fresh) {
      missed_ = 0;
    } else if ((published || missed_ > 0) && missed_ < UINT32_MAX) {
      ++missed_;
    }
    published = false;
    if (!fresh) ++own_.periods_without_command;
    const bool safe = missed_ >= sup.timeout_periods;
    if (safe && !plant_.emulator().safe_reaction()) ++own_.safe_entries;
    plant_.emulator().SetSafeReaction(safe);
    const PeriodRecord rec = plant_.emulator().AdvancePeriod();
    if (plant_.emulator().dynamics_failed()) {
      Finish(PlantRunStatus::kPlantModelFailed);
      return;
    }
    if (rec.plant_safe) ++own_.safe_periods;
    NoteRecord(rec, fresh);
    recorder_.Record(rec, rec.u_Nm, nullptr, period_latency_s_);
    period_latency_s_ = std::nan("");
    ++own_.periods;
    if (rec.step % kPlantStatusEvery == kPlantStatusEvery - 1) SendPlantStatus(rec.saturated);
  }
  progress_.Show(plant_.emulator().step(), n_, "real time");
  // The peer check first: a plant starved past the run's end (a loaded host)
  // must not report a run whose firmware died long before as complete.
  if (now_ns - last_command_ns_ > static_cast<int64_t>(o_.peer_timeout_s * 1e9)) {
    Finish(PlantRunStatus::kPeerTimeout);
    return;
  }
  if (plant_.emulator().step() >= n_) {
    Finish(PlantRunStatus::kOk);
    return;
  }
  state_sent_ns_[protocol::CounterOf(state_frames_)] = now_ns;
  state_sampled_ns_[protocol::CounterOf(state_frames_)] =
      t0_ns_ + static_cast<int64_t>(plant_.emulator().step()) * period_ns_;
  SendState();
}

PlantNodeStats PlantNode::stats() const {
  PlantNodeStats s = own_;
  const PlantPortCounters& pc = plant_.port_counters();
  if (o_.lockstep) {
    s.commands_applied = plant_.commands_applied();
    s.commands_stale = plant_.commands_stale();
    s.periods_without_command = plant_.periods_without_command();
    s.safe_periods = plant_.safe_periods();
    s.safe_entries = plant_.safe_entries();
    s.states_lost_by_stage = plant_.states_unanswerable();
    s.bound_commands_rejected = plant_.bound_commands_rejected();
  }
  s.commands_unbound = pc.commands_unbound;
  s.commands_over_limit = pc.commands_over_limit;
  s.run_nonce = nonce_;
  s.fault_frames_applied = pc.fault_frames_applied;
  s.frames_other = pc.frames_other;
  s.unknown_ids = pc.unknown_ids;
  s.firmware_protocol_version = pc.firmware_protocol_version;
  s.command_e2e = pc.command_e2e;
  s.fault_e2e = pc.fault_e2e;
  return s;
}

}  // namespace hil::plant
