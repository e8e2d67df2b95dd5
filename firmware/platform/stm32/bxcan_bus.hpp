// The control task's CanBus (common/bus/can_bus.hpp) on the bxCAN driver.
//
// Receive/Send map the driver's statuses onto BusStats: a full set of TX
// mailboxes counts as tx_dropped_enobufs (as ENOBUFS on SocketCAN), a FIFO
// overrun as rx_overruns (the frame returned with it is still delivered),
// discarded extended/remote frames as rx_ignored. WaitReadable never waits:
// on the MCU the task is released by the tick (systick.hpp) and only polls.
#pragma once

#include <cstdint>

#include "common/bus/can_bus.hpp"
#include "firmware/platform/stm32/bxcan.hpp"

namespace hil::stm32f4 {

class BxCanBus final : public bus::CanBus {
 public:
  explicit BxCanBus(BxCan& can) : can_(can) {}

  /// Mask filter for `filter` (kernel semantics, 11-bit) in CAN1 bank `bank`.
  [[nodiscard]] BxCanStatus AddFilter(std::uint8_t bank, const bus::IdFilter& filter) {
    return can_.SetStandardIdMask(bank, static_cast<std::uint16_t>(filter.id & 0x7FFU),
                                  static_cast<std::uint16_t>(filter.mask & 0x7FFU));
  }

 private:
  bool DoReceive(protocol::CanFrame& frame) override;
  bool DoSend(const protocol::CanFrame& frame) override;
  bool DoWaitReadable(std::int64_t timeout_ns) override;
  bus::BusStats DoStats() const override;

  BxCan& can_;
  std::uint64_t tx_errors_ = 0;
};

}  // namespace hil::stm32f4
