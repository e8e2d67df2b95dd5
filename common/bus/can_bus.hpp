// Copyright the hil_bench authors.
//
// The bus as the control task sees it: non-blocking receive and send of
// classic CAN frames, one bounded wait, and counters. Implementations:
//   bus::MemoryBus (memory_bus.hpp)            hil-sim, tests
//   host::SocketCanBus (platform/linux)    hil-firmware, hil-plant on vcan0/can0
//   the bxCAN driver (platform/stm32)        the MCU
//
// Pigweed style: the public methods are non-virtual and call private virtual
// Do* hooks, so the contract (and any checks added later) lives in one place.
#pragma once

#include <cstdint>

#include "common/protocol/can_frame.hpp"
#include "common/protocol/messages.hpp"

namespace hil::bus {

/// Counters every transport keeps. All monotonic since the bus was opened.
struct BusStats {
  uint64_t rx = 0;                  ///< data frames handed to Receive()'s caller
  uint64_t tx = 0;                  ///< frames queued for sending
  uint64_t tx_dropped_enobufs = 0;  ///< Send() refused: transmit queue full (ENOBUFS/EAGAIN)
  uint64_t tx_errors = 0;           ///< Send() failed for another reason (bad frame, link down)
  uint64_t rx_error_frames = 0;     ///< bus error frames seen (never handed out as data)
  uint64_t rx_overruns = 0;         ///< frames lost before we read them (queue/FIFO overflow)
  uint64_t rx_ignored = 0;          ///< frames dropped as not ours: extended id, RTR, CAN FD
  uint32_t last_error_class = 0;    ///< error class bits of the latest error frame (CAN_ERR_*)
};

class CanBus {
 public:
  CanBus(const CanBus&) = delete;
  CanBus& operator=(const CanBus&) = delete;

  /// Takes the oldest received frame. Never blocks; false if none is waiting.
  [[nodiscard]] bool Receive(protocol::CanFrame& frame) { return DoReceive(frame); }

  /// Queues a frame. Never blocks; false (and counted in Stats()) if it
  /// could not be queued or is not a valid classic 11-bit frame.
  [[nodiscard]] bool Send(const protocol::CanFrame& frame) { return DoSend(frame); }

  /// Waits until a frame is available or timeout_ns has passed [ns].
  /// timeout_ns = 0 polls, < 0 waits without limit. True if readable.
  /// A transport whose peer runs in the same thread (MemoryBus) never sleeps.
  [[nodiscard]] bool WaitReadable(int64_t timeout_ns) { return DoWaitReadable(timeout_ns); }

  [[nodiscard]] BusStats Stats() const { return DoStats(); }

 protected:
  CanBus() = default;
  // Not virtual on purpose: buses are never deleted through a CanBus*, and a
  // virtual destructor would pull operator delete into the MCU image.
  ~CanBus() = default;

 private:
  virtual bool DoReceive(protocol::CanFrame& frame) = 0;
  virtual bool DoSend(const protocol::CanFrame& frame) = 0;
  virtual bool DoWaitReadable(int64_t timeout_ns) = 0;
  virtual BusStats DoStats() const = 0;
};

/// Receive filter with the kernel's (CAN_RAW_FILTER) semantics: a frame passes
/// if (frame.id & mask) == (id & mask).
struct IdFilter {
  uint32_t id = 0;
  uint32_t mask = 0;
};

/// Accepts one message from any node (node < 0) or from one node (0..15).
constexpr IdFilter MessageFilter(protocol::MessageId message, int node = -1) {
  return node < 0 ? IdFilter{protocol::MakeCanId(message, 0), 0x7F0U}
                  : IdFilter{protocol::MakeCanId(message, static_cast<uint8_t>(node)), 0x7FFU};
}

/// True for what every transport accepts: 11-bit id, DLC 0..8.
constexpr bool IsValidClassicFrame(const protocol::CanFrame& frame) {
  return frame.id <= protocol::kMaxStandardId && frame.dlc <= protocol::kMaxDlc;
}

}  // namespace hil::bus
