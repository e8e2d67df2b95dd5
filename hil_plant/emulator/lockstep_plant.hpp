// The one lockstep stepper: the plant owns time and advances exactly one
// period per answered State.
//
//   send StateFrame() (State k) → Offer() every frame that comes back → once
//   answered(), Advance(): the Command that echoes k takes effect at
//   t_k + command latency, eq. (1) is integrated over [t_k, t_{k+1}), k + 1.
//
// All three drivers run it: hil-sim (in process, over bus::MemoryBus against
// the firmware's ControlTask), hil-plant (over SocketCAN; it adds waiting,
// re-sends and timeouts around it) and the MCU's SIL images. So "lockstep
// over vcan0 equals hil-sim bit for bit" tests the transport, not two copies
// of the loop.
//
// MCU-safe: no heap, no exceptions, no I/O.
#pragma once

#include <cstdint>

#include "common/protocol/e2e.hpp"
#include "common/protocol/messages.hpp"
#include "hil_plant/emulator/plant_emulator.hpp"
#include "hil_plant/emulator/plant_port.hpp"

namespace hil::plant {

/// What one lockstep period's State became on its way out through the
/// fault stage: `copies` frames to send (0: lost or held back, 2:
/// duplicated), then, if has_late, the State the stage held back in the
/// period before (it arrives after its successor: reordered).
struct StateOut {
  protocol::CanFrame frame{};
  uint8_t copies = 1;
  bool has_late = false;
  protocol::CanFrame late{};
};

class LockstepPlant {
 public:
  LockstepPlant(const PlantEmulatorConfig& config, uint8_t node_id, double command_latency_s)
      : emulator_(config),
        port_(node_id, config.max_counter_gap, config.supervision.command_limit_Nm),
        latency_s_(command_latency_s),
        firmware_view_(protocol::E2eChecker::Config{config.max_counter_gap}) {}

  /// State k, to be sent (E2E counter k mod 16: the plant never skips a
  /// period in lockstep, and a re-send repeats the counter). From now on a
  /// Command may answer it: one that arrives before State k was sent answers
  /// nothing the plant published, and is ignored. No fault stage: for
  /// drivers without [fault.bus] (the MCU's SIL image).
  [[nodiscard]] protocol::CanFrame StateFrame() { return StateFrames().frame; }

  /// State k through the seeded fault stage ([fault.bus]): lost (copies 0),
  /// corrupted (one bit flipped), duplicated (copies 2) or as it is. A re-send
  /// of the same period repeats the same fate. When the firmware will see no
  /// valid new State k (lost, corrupted, or a counter gap beyond what its
  /// E2E check tolerates: the plant runs the same check over what it
  /// delivered), no answer can come and the period is decided at once
  /// (ready()): the plant holds its last Command for it, with no waiting.
  [[nodiscard]] StateOut StateFrames() {
    StateOut out;
    out.frame = StateFrameOf(emulator_, port_.node_id(), protocol::CounterOf(emulator_.step()));
    const bool first = !state_sent_;
    if (first) {
      state_digest_ = out.frame.data[0];
      port_.NoteStateSent(protocol::CounterOf(emulator_.step()), state_digest_, true);
      state_fate_ = FateOf(model::LinkDirection::kState);
      // One State held back at a time: the stage never holds two in a row.
      if (late_state_) state_fate_.reordered = false;
      // Held back, State k reaches the firmware only after State k + 1.
      expect_answer_ = !state_fate_.reordered && DeliverEncodedState(out.frame, state_fate_);
    }
    state_sent_ = true;
    if (state_fate_.lost || state_fate_.reordered) out.copies = 0;
    if (state_fate_.corrupt) FlipBit(out.frame, state_fate_.flip_bit);
    if (state_fate_.duplicate) out.copies = 2;
    if (first) {
      if (late_state_) {
        // Last period's held-back State goes out right behind this one when
        // the firmware takes this one as new: behind it the older counter is
        // refused (a counter step of 15 is beyond any accepted gap, at most
        // 14), so a State is never stepped on out of order. When this one
        // does not reach the firmware (lost, corrupted), the held one is lost
        // with it.
        late_state_ = false;
        if (expect_answer_) {
          out.has_late = true;
          out.late = late_state_frame_;
          (void)DeliverToFirmwareView(out.late, model::FrameFate{});  // refused, as there
        }
      }
      if (state_fate_.reordered) {
        late_state_ = true;
        late_state_frame_ = out.frame;
      }
      if (late_command_) {
        // Last period's held-back Command arrives after State k + 1 was
        // sent: it answers a State no longer answerable (stale, counted).
        late_command_ = false;
        (void)OfferOne(late_command_frame_);
      }
      if (!expect_answer_) {
        decided_ = true;
        ++states_unanswerable_;
      }
    }
    return out;
  }

  /// Validates a frame that came back. True when it is the Command that
  /// answers State k (then answered() holds until Advance()). The fault
  /// stage acts on the first Command bound to State k (echo and digest): it
  /// may drop it, flip a bit, deliver it twice or delay it; a bound Command
  /// that is dropped, corrupted or rejected decides the period without a
  /// fresh Command.
  bool Offer(const protocol::CanFrame& f) {
    protocol::CanFrame g = f;
    int copies = 1;
    if (stage_on() && state_sent_ && !decided_ && !answered_ && !command_fate_done_ &&
        IsBoundCommand(f)) {
      command_fate_done_ = true;
      command_fate_ = FateOf(model::LinkDirection::kCommand);
      if (command_fate_.corrupt) {
        FlipBit(g, command_fate_.flip_bit);
        ++stage_gap_;
      }
      if (command_fate_.lost || command_fate_.reordered) {
        // Lost, or held back until after the next State (then stale).
        decided_ = true;
        if (!command_fate_.corrupt) ++stage_gap_;
        if (command_fate_.reordered) {
          late_command_ = true;
          late_command_frame_ = g;
        }
        return false;
      }
      if (command_fate_.duplicate) copies = 2;
    }
    bool took = false;
    for (int i = 0; i < copies; ++i) took = OfferOne(g) || took;
    return took;
  }

  /// The Command that answers State k has arrived.
  [[nodiscard]] bool answered() const { return answered_; }
  /// Period k may be advanced: answered, or decided without a fresh Command.
  [[nodiscard]] bool ready() const { return answered_ || decided_; }

  /// The Command in effect: the one that answered State k, else the last
  /// one held [N·m].
  [[nodiscard]] double command_Nm() const { return command_Nm_; }

  /// Applies the answering Command (if any) at t_k + latency (+ the fault
  /// stage's delay) and integrates period k under the drive's supervision:
  /// after timeout_periods periods in a row without a fresh Command, the
  /// safe reaction ([plant.supervision]) instead of the held command.
  PeriodRecord Advance() {
    if (answered_) {
      const double delay_s = command_fate_done_ ? command_fate_.delay_s : 0.0;
      (void)emulator_.ScheduleCommand(command_Nm_, emulator_.time_s() + latency_s_ + delay_s);
      ++commands_applied_;
      missed_ = 0;
    } else if (missed_ < UINT32_MAX) {
      ++missed_;
      ++periods_without_command_;
    }
    const bool safe = missed_ >= emulator_.config().supervision.timeout_periods;
    if (safe && !emulator_.safe_reaction()) ++safe_entries_;
    emulator_.SetSafeReaction(safe);
    answered_ = false;
    decided_ = false;
    state_sent_ = false;
    command_fate_done_ = false;
    port_.ForgetStates();
    const PeriodRecord rec = emulator_.AdvancePeriod();
    if (rec.plant_safe) ++safe_periods_;
    return rec;
  }

  [[nodiscard]] uint64_t step() const { return emulator_.step(); }
  /// A real-time driver (hil-plant --realtime) owns time itself and applies
  /// each Command at its receive time: it uses the emulator and the port
  /// directly instead of Offer()/Advance().
  [[nodiscard]] PlantEmulator& emulator() { return emulator_; }
  [[nodiscard]] PlantPort& port() { return port_; }
  [[nodiscard]] const PlantEmulator& emulator() const { return emulator_; }
  [[nodiscard]] const PlantPortCounters& port_counters() const { return port_.counters(); }
  [[nodiscard]] uint64_t commands_applied() const { return commands_applied_; }
  /// Valid Commands that answered an older State (late, or re-sent).
  [[nodiscard]] uint64_t commands_stale() const { return commands_stale_; }
  /// Periods integrated without a fresh Command (held, or the safe reaction).
  [[nodiscard]] uint64_t periods_without_command() const { return periods_without_command_; }
  [[nodiscard]] uint64_t safe_periods() const { return safe_periods_; }
  [[nodiscard]] uint64_t safe_entries() const { return safe_entries_; }
  /// States the firmware could not use (lost, corrupted, beyond its gap).
  [[nodiscard]] uint64_t states_unanswerable() const { return states_unanswerable_; }
  /// Bound Commands rejected by E2E or the limit, not explained by the stage:
  /// in lockstep a sign the two ends no longer agree (the driver stops).
  [[nodiscard]] uint64_t bound_commands_rejected() const { return bound_rejected_; }

  /// Inverts bit `bit` (0..63) of the frame's data (the fault stage's corruption).
  static void FlipBit(protocol::CanFrame& f, uint8_t bit) {
    f.data[bit / 8U] = static_cast<uint8_t>(f.data[bit / 8U] ^ (1U << (bit % 8U)));
  }

  /// A CRC-valid Command of this node bound to a State the plant sent.
  [[nodiscard]] bool IsBoundCommand(const protocol::CanFrame& f) const {
    if (protocol::NodeIdOf(f.id) != port_.node_id() ||
        protocol::MessageIdOf(f.id) != static_cast<uint8_t>(protocol::MessageId::kCommand)) {
      return false;
    }
    protocol::CommandMsg c{};
    return protocol::Decode(f, c) == protocol::DecodeStatus::kOk && port_.IsBound(c);
  }

 private:
  [[nodiscard]] bool stage_on() const { return emulator_.bus_faults_active(); }

  [[nodiscard]] model::FrameFate FateOf(model::LinkDirection d) const {
    if (!stage_on()) return model::FrameFate{};
    return model::FateOf(emulator_.bus_faults(), d, emulator_.step(), emulator_.time_s());
  }

  // The same for the State just encoded (StateFrameOf): encoded (DLC 8; 0
  // when the node id was refused) and not corrupted, it always decodes (id,
  // DLC, CRC, every field in range), so only its counter is left to check.
  bool DeliverEncodedState(const protocol::CanFrame& frame, const model::FrameFate& fate) {
    if (fate.lost || fate.corrupt || frame.dlc == 0) return DeliverToFirmwareView(frame, fate);
    return protocol::IsNewData(firmware_view_.Check(protocol::DecodeStatus::kOk, frame));
  }

  // The firmware's E2E check of States, run on what the stage delivers:
  // whether the firmware will see new data (and so answer).
  bool DeliverToFirmwareView(const protocol::CanFrame& frame, const model::FrameFate& fate) {
    if (fate.lost) return false;
    protocol::CanFrame g = frame;
    if (fate.corrupt) FlipBit(g, fate.flip_bit);
    protocol::StateMsg s{};
    const protocol::E2eResult r = firmware_view_.Check(protocol::Decode(g, s), g);
    return protocol::IsNewData(r);
  }


  bool OfferOne(const protocol::CanFrame& f) {
    protocol::CommandMsg c{};
    const bool accepted = port_.Accept(f, emulator_, c);
    const CommandVerdict v = port_.last_verdict();
    if (v == CommandVerdict::kUnbound) ++commands_stale_;
    if (!state_sent_ || answered_ || decided_) return false;
    if (!accepted) {
      if (v == CommandVerdict::kBadFrame && command_fate_done_ && command_fate_.corrupt) {
        decided_ = true;  // the stage corrupted the answer: no fresh Command
      } else if (v == CommandVerdict::kNotNew || v == CommandVerdict::kOverLimit) {
        // The firmware's answer to State k, refused: a period without a fresh
        // Command. Over the limit is the firmware's fault (counted); an E2E
        // refusal of a bound answer that the stage's own losses since the
        // last accepted Command do not explain means the ends disagree.
        decided_ = true;
        if (v == CommandVerdict::kNotNew && stage_gap_ == 0) ++bound_rejected_;
      }
      return false;
    }
    stage_gap_ = 0;
    answered_ = true;
    command_Nm_ = c.u_Nm;
    return true;
  }

  PlantEmulator emulator_;
  PlantPort port_;
  double latency_s_;
  protocol::E2eChecker firmware_view_;
  double command_Nm_ = 0.0;
  uint64_t commands_applied_ = 0;
  uint64_t commands_stale_ = 0;
  uint64_t periods_without_command_ = 0;
  uint64_t safe_periods_ = 0;
  uint64_t safe_entries_ = 0;
  uint64_t states_unanswerable_ = 0;
  uint64_t bound_rejected_ = 0;
  uint32_t missed_ = 0;  // periods in a row without a fresh Command
  uint32_t stage_gap_ = 0;  // Commands the stage dropped or corrupted since the last accepted
  model::FrameFate state_fate_{};
  model::FrameFate command_fate_{};
  uint8_t state_digest_ = 0;
  bool answered_ = false;
  bool decided_ = false;
  bool expect_answer_ = true;
  bool state_sent_ = false;
  bool command_fate_done_ = false;
  bool late_state_ = false;  // a State held back by the stage, to follow the next one
  protocol::CanFrame late_state_frame_{};
  bool late_command_ = false;  // a bound Command held back, offered after the next State
  protocol::CanFrame late_command_frame_{};
};

}  // namespace hil::plant
