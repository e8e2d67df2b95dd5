// The plant's end of the protocol: every frame the plant receives is
// validated here (id, node, length, CRC over the data id, ranges, E2E
// counter) before anything uses it. Rejected frames are counted by reason and
// never applied. Live FaultInject frames act on the emulator here; Commands
// are handed back to the caller, who decides when they take effect (lockstep:
// at t_k + latency; real time: at their receive time).
//
// Command binding: a Command is bound when its echo and its StateDigest name
// a State the plant sent (NoteStateSent: the State's counter and CRC byte).
// Only bound Commands reach the E2E counter check, so frames forged on the
// Command id cannot move the stream's reference; unbound ones are counted.
// A bound Command whose |u| exceeds the configured limit is rejected and
// counted, never applied.
//
// MCU-safe (no heap, no exceptions): the SIL images use it through
// LockstepPlant.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "common/protocol/e2e.hpp"
#include "common/protocol/messages.hpp"
#include "hil_plant/emulator/plant_emulator.hpp"

namespace hil::plant {

/// What the plant's port has seen. Monotonic since construction.
struct PlantPortCounters {
  uint64_t commands_accepted = 0;     ///< new, valid Commands handed to the caller
  uint64_t commands_unbound = 0;      ///< CRC-valid Commands answering no State the plant sent
  uint64_t commands_over_limit = 0;   ///< bound Commands with |u| above the limit: rejected
  uint64_t fault_frames_applied = 0;  ///< FaultInject frames applied to the emulator
  uint64_t frames_other = 0;          ///< valid ids of other messages or other nodes
  uint64_t unknown_ids = 0;           ///< ids that are no message of the protocol
  uint8_t firmware_protocol_version = 0;  ///< from the firmware's status (0: not seen)
  bool firmware_seen = false;             ///< a valid FirmwareStatus has arrived
  protocol::E2eCounters command_e2e{};
  protocol::E2eCounters fault_e2e{};

  /// Frames rejected by validation, all reasons.
  [[nodiscard]] uint64_t rejected() const {
    return command_e2e.Rejected() + fault_e2e.Rejected() + unknown_ids + commands_unbound +
           commands_over_limit;
  }
};

/// What became of the last Command-id frame for this node.
enum class CommandVerdict : uint8_t {
  kNone = 0,      ///< the last frame was no Command for this node
  kAccepted,      ///< bound, E2E new data, within the limit: handed to the caller
  kBadFrame,      ///< failed decoding (CRC, length, range)
  kUnbound,       ///< answers no State the plant sent (echo + digest)
  kNotNew,        ///< bound, but E2E said repeated or wrong sequence
  kOverLimit,     ///< bound and new, but |u| above the limit
};

class PlantPort {
 public:
  /// `max_counter_gap`: the largest accepted Command counter step (E2E);
  /// `command_limit_Nm`: |u| above it is rejected [N·m].
  explicit PlantPort(uint8_t node_id, uint8_t max_counter_gap = protocol::kDefaultMaxCounterGap,
                     double command_limit_Nm = 1e300)
      : node_(node_id),
        limit_Nm_(command_limit_Nm),
        command_checker_(protocol::E2eChecker::Config{max_counter_gap}) {}

  /// A State with this counter and CRC byte went out. `only_this`: forget the
  /// others (lockstep: only the current State may be answered); otherwise
  /// the last 16 States sent (one per counter value) stay answerable.
  void NoteStateSent(uint8_t counter, uint8_t digest, bool only_this) {
    if (only_this) bound_mask_ = 0;
    const uint8_t c = protocol::CounterOf(counter);
    digests_[c] = digest;
    bound_mask_ = static_cast<uint16_t>(bound_mask_ | (1U << c));
    newest_ = c;
  }
  /// A Command answering the State with counter `echo` was applied: that
  /// State and every older one may not be answered again (real time: a
  /// Command re-sent for a State already answered is not fresh).
  void ForgetUpTo(uint8_t echo) {
    const uint8_t e = protocol::CounterOf(echo);
    const unsigned n = protocol::CounterDelta(protocol::NextCounter(newest_), e) + 1U;
    for (unsigned i = 0; i < n; ++i) {
      const uint8_t c = protocol::CounterOf(static_cast<uint64_t>(e + protocol::kCounterModulus - i));
      bound_mask_ = static_cast<uint16_t>(bound_mask_ & ~(1U << c));
    }
  }
  /// No State may be answered any more (e.g. once its Command was applied).
  void ForgetStates() { bound_mask_ = 0; }

  /// Whether a decoded Command answers a State the plant sent.
  [[nodiscard]] bool IsBound(const protocol::CommandMsg& c) const {
    const uint8_t e = protocol::CounterOf(c.echo_counter);
    return ((bound_mask_ >> e) & 1U) != 0 && digests_[e] == c.state_digest;
  }

  [[nodiscard]] CommandVerdict last_verdict() const { return verdict_; }

  /// Validates one received frame. FaultInject frames are applied to
  /// `emulator` at once. Returns true, with `command` filled, for a new,
  /// valid Command for this node.
  [[nodiscard]] bool Accept(const protocol::CanFrame& f, PlantEmulator& emulator,
                            protocol::CommandMsg& command) {
    verdict_ = CommandVerdict::kNone;
    if (!protocol::IsKnownMessage(f.id)) {
      ++counters_.unknown_ids;
      return false;
    }
    if (protocol::NodeIdOf(f.id) != node_) {
      ++counters_.frames_other;
      return false;
    }
    switch (static_cast<protocol::MessageId>(protocol::MessageIdOf(f.id))) {
      case protocol::MessageId::kCommand: {
        protocol::CommandMsg c{};
        const protocol::DecodeStatus st = protocol::Decode(f, c);
        if (st == protocol::DecodeStatus::kOk && !IsBound(c)) {
          ++counters_.commands_unbound;
          verdict_ = CommandVerdict::kUnbound;
          return false;
        }
        const protocol::E2eResult r = command_checker_.Check(st, f);
        counters_.command_e2e = command_checker_.counters();
        if (st != protocol::DecodeStatus::kOk) {
          verdict_ = CommandVerdict::kBadFrame;
          return false;
        }
        if (!protocol::IsNewData(r)) {
          verdict_ = CommandVerdict::kNotNew;
          return false;
        }
        if (!(std::fabs(c.u_Nm) <= limit_Nm_)) {
          ++counters_.commands_over_limit;
          verdict_ = CommandVerdict::kOverLimit;
          return false;
        }
        verdict_ = CommandVerdict::kAccepted;
        ++counters_.commands_accepted;
        command = c;
        return true;
      }
      case protocol::MessageId::kFaultInject: {
        protocol::FaultInjectMsg fi{};
        const protocol::DecodeStatus st = protocol::Decode(f, fi);
        const protocol::E2eResult r = fault_checker_.Check(st, f);
        counters_.fault_e2e = fault_checker_.counters();
        if (!protocol::IsNewData(r)) return false;
        if (fi.mode == protocol::FaultMode::kOverrideDelta) {
          emulator.SetDeltaOverride(fi.delta);
        } else if (fi.mode == protocol::FaultMode::kOverrideLinkLoss) {
          emulator.SetLinkLossOverride(fi.loss_share);
        } else {
          emulator.ClearDeltaOverride();
          emulator.ClearLinkLossOverride();
        }
        ++counters_.fault_frames_applied;
        return false;
      }
      case protocol::MessageId::kFirmwareStatus: {
        protocol::FirmwareStatusMsg fs{};
        if (protocol::Decode(f, fs) == protocol::DecodeStatus::kOk) {
          counters_.firmware_seen = true;
          counters_.firmware_protocol_version = fs.protocol_version;
        }
        return false;
      }
      default:
        ++counters_.frames_other;
        return false;
    }
  }

  [[nodiscard]] const PlantPortCounters& counters() const { return counters_; }
  [[nodiscard]] uint8_t node_id() const { return node_; }

 private:
  uint8_t node_;
  double limit_Nm_;
  PlantPortCounters counters_{};
  protocol::E2eChecker command_checker_;
  // FaultInject comes from a person's tool, not a periodic sender: any step
  // forward is accepted, only repeats and conflicts are not.
  protocol::E2eChecker fault_checker_{protocol::E2eChecker::Config{15}};
  std::array<uint8_t, protocol::kCounterModulus> digests_{};  // CRC byte of each State sent
  uint16_t bound_mask_ = 0;  // bit c: a State with counter c may be answered
  uint8_t newest_ = 0;       // counter of the newest State sent
  CommandVerdict verdict_ = CommandVerdict::kNone;
};

/// The State frame for the emulator's current sample (as its sensor reads
/// it), with E2E counter c.
[[nodiscard]] inline protocol::CanFrame StateFrameOf(PlantEmulator& emulator, uint8_t node,
                                                     uint8_t counter) {
  protocol::CanFrame f{};
  const model::PlantState sensed = emulator.SensedState();
  const protocol::StateMsg s{sensed.position_rad, sensed.velocity_rad_s, counter};
  (void)protocol::Encode(s, node, f);
  return f;
}

}  // namespace hil::plant
