// Copyright the hil_bench authors.
//
// Version of the bench's CAN protocol (common/protocol/messages.hpp and
// hil_bench.dbc). Both ends carry it in their status frames (PlantStatus,
// FirmwareStatus byte 7); a receiver that sees another version stops with a
// clear message instead of guessing.
//
// Bump it whenever a frame's id, DLC, data id, bit layout, scaling or the
// meaning of a field changes, update hil_bench.dbc (VERSION line) and
// docs/protocol.md, and add a line here.
//
// Changelog
//   1  First version: State 0x01, Command 0x02, FaultInject 0x03, RunControl 0x04,
//      PlantStatus 0x10, FirmwareStatus 0x11; id = message_id << 4 | node_id;
//      E2E profile-1-like CRC-8 SAE J1850 over the implicit data id + 4-bit counter.
//   2  Command byte 7 (was reserved) = StateDigest: byte 0 (CRC) of the State it
//      answers (binding with EchoCounter); RunControl bits 48..63 (were reserved)
//      = RunNonce, chosen by the plant per run, a stop must carry the start's;
//      PlantStatus flag bit 3 = CommandTimeout (the plant's supervision reacted).
//   3  State Position and Velocity: the field's lowest raw value (-2^27, -2^23)
//      = NotAvailable (the sensor has no valid reading; decodes to NaN), the
//      valid range is symmetric; FaultInject DLC 6, Mode 2 = OverrideLinkLoss
//      with LossShare in bits 32..47 (mode 0 also clears it).
#pragma once

#include <cstdint>

namespace hil::protocol {

inline constexpr uint8_t kProtocolVersion = 3;

}  // namespace hil::protocol
