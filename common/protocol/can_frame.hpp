// Copyright the hil_bench authors.
//
// The one CAN frame type the protocol, the control task and the plant use.
// Transports (SocketCAN, bxCAN, the in-memory bus) convert to and from it, so
// nothing above the transport sees struct can_frame or a mailbox register.
#pragma once

#include <array>
#include <cstdint>

namespace hil::protocol {

/// Largest 11-bit (standard, CAN 2.0A) identifier.
inline constexpr uint32_t kMaxStandardId = 0x7FF;
/// Classic CAN carries at most 8 data bytes.
inline constexpr uint8_t kMaxDlc = 8;

/// A classic CAN 2.0A data frame: 11-bit id, 0..8 bytes. No extended ids,
/// no remote frames, no CAN FD: transports drop those before they get here.
struct CanFrame {
  uint32_t id = 0;                   ///< 11-bit standard identifier (0..0x7FF)
  uint8_t dlc = 0;                   ///< number of data bytes (0..8)
  std::array<uint8_t, 8> data = {};  ///< payload; bytes past dlc are don't-care
  uint64_t rx_timestamp_ns = 0;  ///< receive time stamp [ns]; 0 = none (transport-defined clock)
};

}  // namespace hil::protocol
