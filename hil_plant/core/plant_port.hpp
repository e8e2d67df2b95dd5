// The plant's end of the protocol: every frame the plant receives is
// validated here (id, node, length, CRC over the data id, ranges, E2E
// counter) before anything uses it. Rejected frames are counted by reason and
// never applied. Live FaultInject frames act on the emulator here; Commands
// are handed back to the caller, who decides when they take effect (lockstep:
// at t_k + latency; real time: at their receive time).
//
// MCU-safe (no heap, no exceptions): the SIL images use it through
// LockstepPlant.
#pragma once

#include <cstdint>

#include "common/protocol/e2e.hpp"
#include "common/protocol/messages.hpp"
#include "hil_plant/core/plant_emulator.hpp"

namespace hil::plant {

/// What the plant's port has seen. Monotonic since construction.
struct PlantPortCounters {
  uint64_t commands_accepted = 0;     ///< new, valid Commands handed to the caller
  uint64_t fault_frames_applied = 0;  ///< FaultInject frames applied to the emulator
  uint64_t frames_other = 0;          ///< valid ids of other messages or other nodes
  uint64_t unknown_ids = 0;           ///< ids that are no message of the protocol
  uint8_t firmware_protocol_version = 0;  ///< from the firmware's status (0: not seen)
  bool firmware_seen = false;             ///< a valid FirmwareStatus has arrived
  protocol::E2eCounters command_e2e{};
  protocol::E2eCounters fault_e2e{};

  /// Frames rejected by validation, all reasons.
  [[nodiscard]] uint64_t rejected() const {
    return command_e2e.Rejected() + fault_e2e.Rejected() + unknown_ids;
  }
};

class PlantPort {
 public:
  /// The Commands checker tolerates counter gaps up to this (frames lost
  /// on the bus between two Commands still leave the stream valid).
  static constexpr uint8_t kMaxCounterGap = 15;

  explicit PlantPort(uint8_t node_id) : node_(node_id) {}

  /// Validates one received frame. FaultInject frames are applied to
  /// `emulator` at once. Returns true, with `command` filled, for a new,
  /// valid Command for this node.
  [[nodiscard]] bool Accept(const protocol::CanFrame& f, PlantEmulator& emulator,
                            protocol::CommandMsg& command) {
    if (!protocol::FindMessage(f.id)) {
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
        const protocol::DecodeStatus st = protocol::Decode(f, c);  // before reading c.counter
        const protocol::E2eResult r = command_checker_.Check(st, c.counter);
        counters_.command_e2e = command_checker_.counters();
        if (!protocol::IsNewData(r)) return false;
        ++counters_.commands_accepted;
        command = c;
        return true;
      }
      case protocol::MessageId::kFaultInject: {
        protocol::FaultInjectMsg fi{};
        const protocol::DecodeStatus st = protocol::Decode(f, fi);
        const protocol::E2eResult r = fault_checker_.Check(st, fi.counter);
        counters_.fault_e2e = fault_checker_.counters();
        if (!protocol::IsNewData(r)) return false;
        if (fi.mode == protocol::FaultMode::kOverrideDelta) {
          emulator.SetDeltaOverride(fi.delta);
        } else {
          emulator.ClearDeltaOverride();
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
  PlantPortCounters counters_{};
  protocol::E2eChecker command_checker_{protocol::E2eChecker::Config{kMaxCounterGap}};
  protocol::E2eChecker fault_checker_{protocol::E2eChecker::Config{kMaxCounterGap}};
};

/// The State frame for the emulator's current sample, with E2E counter c.
[[nodiscard]] inline protocol::CanFrame StateFrameOf(const PlantEmulator& emulator, uint8_t node,
                                                     uint8_t counter) {
  protocol::CanFrame f{};
  const protocol::StateMsg s{emulator.state().position_rad, emulator.state().velocity_rad_s,
                             counter};
  (void)protocol::Encode(s, node, f);
  return f;
}

}  // namespace hil::plant
