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
#include "hil_plant/core/plant_emulator.hpp"
#include "hil_plant/core/plant_port.hpp"

namespace hil::plant {

class LockstepPlant {
 public:
  LockstepPlant(const PlantEmulatorConfig& config, uint8_t node_id, double command_latency_s)
      : emulator_(config), port_(node_id), latency_s_(command_latency_s) {}

  /// State k, to be sent (E2E counter k mod 16: the plant never skips a
  /// period in lockstep, and a re-send repeats the counter). From now on a
  /// Command may answer it: one that arrives before State k was sent answers
  /// nothing the plant published, and is ignored.
  [[nodiscard]] protocol::CanFrame StateFrame() {
    state_sent_ = true;
    return StateFrameOf(emulator_, port_.node_id(), protocol::CounterOf(emulator_.step()));
  }

  /// Validates a frame that came back. True when it is the Command that
  /// answers State k (then answered() holds until Advance()).
  bool Offer(const protocol::CanFrame& f) {
    protocol::CommandMsg c{};
    if (!port_.Accept(f, emulator_, c)) return false;
    // No State out yet, or a second Command for the same State (keep the first).
    if (!state_sent_ || answered_) return false;
    if (c.echo_counter != protocol::CounterOf(emulator_.step())) {
      ++commands_stale_;
      return false;
    }
    answered_ = true;
    command_Nm_ = c.u_Nm;
    return true;
  }

  [[nodiscard]] bool answered() const { return answered_; }

  /// The Command that answered State k [N·m] (valid once answered()).
  [[nodiscard]] double command_Nm() const { return command_Nm_; }

  /// Applies the answering Command at t_k + latency and integrates period k.
  /// Call only once answered().
  PeriodRecord Advance() {
    (void)emulator_.ScheduleCommand(command_Nm_, emulator_.time_s() + latency_s_);
    answered_ = false;
    state_sent_ = false;
    ++commands_applied_;
    return emulator_.AdvancePeriod();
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

 private:
  PlantEmulator emulator_;
  PlantPort port_;
  double latency_s_;
  double command_Nm_ = 0.0;
  uint64_t commands_applied_ = 0;
  uint64_t commands_stale_ = 0;
  bool answered_ = false;
  bool state_sent_ = false;
};

}  // namespace hil::plant
