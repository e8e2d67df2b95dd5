#include "firmware/platform/stm32/bxcan_bus.hpp"

namespace hil::stm32f4 {

bool BxCanBus::DoReceive(protocol::CanFrame& frame) {
  const BxCanStatus status = can_.Receive(frame);
  return status == BxCanStatus::kOk || status == BxCanStatus::kFifoOverrun;
}

bool BxCanBus::DoSend(const protocol::CanFrame& frame) {
  const BxCanStatus status = can_.Transmit(frame);
  if (status == BxCanStatus::kOk) return true;
  if (status != BxCanStatus::kMailboxesFull) ++tx_errors_;  // counted by the driver otherwise
  return false;
}

bool BxCanBus::DoWaitReadable(std::int64_t /*timeout_ns*/) { return can_.FramesPending() > 0; }

bus::BusStats BxCanBus::DoStats() const {
  const BxCanCounters& c = can_.counters();
  bus::BusStats s;
  s.rx = c.rx_frames;
  s.tx = c.tx_queued;
  s.tx_dropped_enobufs = c.tx_mailboxes_full;
  s.tx_errors = tx_errors_;
  s.rx_overruns = c.rx_overruns;
  s.rx_ignored = c.rx_dropped;
  s.last_error_class = static_cast<std::uint32_t>(can_.last_error());
  return s;
}

}  // namespace hil::stm32f4
