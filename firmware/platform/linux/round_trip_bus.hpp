// A CanBus decorator for hil-firmware's real-time loop that feeds the round
// trip meter (Command sent → next State received) without extra clock reads:
// States are stamped by the kernel (SO_TIMESTAMPNS, CLOCK_REALTIME, shifted
// onto CLOCK_MONOTONIC by an offset read once before the loop), and the send
// time of a Command is the loop's own `done` clock read (CommitSend). Each
// clock read is a system call under User-Mode Linux. No allocation.
#pragma once

#include <cstdint>

#include "common/bus/can_bus.hpp"
#include "common/host/linux_clock.hpp"
#include "common/protocol/messages.hpp"
#include "firmware/app/loop_timing.hpp"

namespace hil::firmware {

using HostTiming = app::LoopTiming<>;

class RoundTripBus final : public bus::CanBus {
 public:
  RoundTripBus(bus::CanBus& inner, HostTiming& timing) : inner_(inner), timing_(timing) {}

  /// Starts measuring; realtime_minus_monotonic_ns shifts the receive stamps.
  void Arm(int64_t realtime_minus_monotonic_ns) {
    offset_ns_ = realtime_minus_monotonic_ns;
    armed_ = true;
  }

  /// Kernel receive stamp of the newest State [ns, CLOCK_MONOTONIC] (armed).
  [[nodiscard]] int64_t last_state_rx_ns() const { return last_state_rx_ns_; }
  /// Kernel receive stamp of the plant's start frame [ns, CLOCK_MONOTONIC]
  /// (0 if it had none): t = 0 of the plant's clock, as seen here.
  [[nodiscard]] int64_t start_rx_ns() const {
    return control_rx_realtime_ns_ ? control_rx_realtime_ns_ - offset_ns_ : 0;
  }

  /// The Command sent this period (if any) left at `sent_ns` [CLOCK_MONOTONIC].
  void CommitSend(int64_t sent_ns) {
    if (!send_pending_) return;
    send_pending_ = false;
    meter_.OnCommandSent(sent_echo_, sent_ns);
  }

 private:
  static bool Is(const protocol::CanFrame& f, protocol::MessageId m) {
    return protocol::MessageIdOf(f.id) == static_cast<uint8_t>(m);
  }

  bool DoReceive(protocol::CanFrame& f) override {
    if (!inner_.Receive(f)) return false;
    if (Is(f, protocol::MessageId::kRunControl) && control_rx_realtime_ns_ == 0) {
      control_rx_realtime_ns_ = static_cast<int64_t>(f.rx_timestamp_ns);  // the start frame
    }
    protocol::StateMsg s{};
    if (armed_ && Is(f, protocol::MessageId::kState) &&
        protocol::Decode(f, s) == protocol::DecodeStatus::kOk) {
      const int64_t rx = f.rx_timestamp_ns ? static_cast<int64_t>(f.rx_timestamp_ns) - offset_ns_
                                           : host::MonotonicNs();
      last_state_rx_ns_ = rx;
      const int64_t rt = meter_.OnStateReceived(s.counter, rx);
      if (rt >= 0) timing_.round_trip.Add(rt);
    }
    return true;
  }

  bool DoSend(const protocol::CanFrame& f) override {
    if (!inner_.Send(f)) return false;
    protocol::CommandMsg c{};
    if (armed_ && Is(f, protocol::MessageId::kCommand) &&
        protocol::Decode(f, c) == protocol::DecodeStatus::kOk) {
      sent_echo_ = c.echo_counter;
      send_pending_ = true;
    }
    return true;
  }

  bool DoWaitReadable(int64_t timeout_ns) override { return inner_.WaitReadable(timeout_ns); }
  bus::BusStats DoStats() const override { return inner_.Stats(); }

  bus::CanBus& inner_;
  HostTiming& timing_;
  app::RoundTripMeter meter_{};
  int64_t offset_ns_ = 0;
  int64_t last_state_rx_ns_ = 0;
  int64_t control_rx_realtime_ns_ = 0;
  uint8_t sent_echo_ = 0;
  bool send_pending_ = false;
  bool armed_ = false;
};

}  // namespace hil::firmware
