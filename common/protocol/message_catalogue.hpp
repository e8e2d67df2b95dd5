// Copyright the hil_bench authors.
//
// The bench's CAN message catalogue: identifiers, E2E data ids, scales and
// limits, each message's struct and its field table (kStateFields ...
// kFirmwareStatusFields, reachable through kMessages). One definition for
// the firmware, the plant emulator, hil-sim and the tools; the codec that
// walks these tables is message_codec.hpp. hil_bench.dbc describes the same
// frames for cantools/SavvyCAN/Wireshark, and
// tests/protocol/dbc_agreement_test.cpp keeps the two in agreement.
// docs/protocol.md has the tables and the lockstep handshake.
//
// Identifier (11 bits): id = message_id << 4 | node_id, message_id 7 bits,
// node_id 4 bits (0..15). Lower id wins arbitration, so the control path
// (State, Command) has the lowest message ids.
//
// Layout: little-endian (Intel) bit numbering, bit n is bit (n % 8) of byte
// n / 8. Every frame starts with byte 0 = E2E CRC and bits 8..11 = counter
// (e2e.hpp). Physical value = raw * LSB (1 / the field's scale).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "common/protocol/can_frame.hpp"
#include "common/protocol/e2e.hpp"
#include "common/protocol/protocol_version.hpp"

namespace hil::protocol {

// ---------------------------------------------------------------------------
// Identifiers

inline constexpr uint8_t kMaxNodeId = 15;
inline constexpr uint8_t kMaxMessageId = 0x7F;

enum class MessageId : uint8_t {
  kState = 0x01,           ///< plant -> firmware, every period
  kCommand = 0x02,         ///< firmware -> plant, answers a State
  kFaultInject = 0x03,     ///< tool -> plant, sets or clears a live delta override
  kRunControl = 0x04,      ///< plant -> firmware, start (lockstep / real time) and stop
  kPlantStatus = 0x10,     ///< plant -> all, heartbeat
  kFirmwareStatus = 0x11,  ///< firmware -> all, heartbeat
};

constexpr uint32_t MakeCanId(MessageId message, uint8_t node_id) {
  return (static_cast<uint32_t>(message) << 4) | (node_id & 0x0FU);
}
constexpr uint8_t MessageIdOf(uint32_t can_id) {
  return static_cast<uint8_t>((can_id >> 4) & kMaxMessageId);
}
constexpr uint8_t NodeIdOf(uint32_t can_id) { return static_cast<uint8_t>(can_id & 0x0FU); }

/// Implicit E2E data ids (never sent; covered by the CRC). High byte 0xB1 is
/// this bench's, low byte the message id, so each message has its own.
inline constexpr uint16_t kStateDataId = 0xB101;
inline constexpr uint16_t kCommandDataId = 0xB102;
inline constexpr uint16_t kFaultInjectDataId = 0xB103;
inline constexpr uint16_t kRunControlDataId = 0xB104;
inline constexpr uint16_t kPlantStatusDataId = 0xB110;
inline constexpr uint16_t kFirmwareStatusDataId = 0xB111;

// ---------------------------------------------------------------------------
// Scaling (raw integer <-> physical). Scales are exact powers of ten.

inline constexpr double kPositionScale = 1e6;  ///< raw per rad (LSB 1e-6 rad)
inline constexpr double kVelocityScale = 1e4;  ///< raw per rad/s (LSB 1e-4 rad/s)
inline constexpr double kTorqueScale = 1e6;    ///< raw per N·m (LSB 1e-6 N·m)
inline constexpr double kDeltaScale = 1e4;     ///< raw per unit of delta (LSB 1e-4)

// Position and Velocity keep their field's lowest value for "not available"
// (the sensor has no valid reading: a NaN or inf is sent as it, and decodes
// to NaN; DBC VAL_ "NotAvailable"), as J1939 and CANopen reserve one for an
// error indicator. Their valid range is symmetric (protocol 3).
inline constexpr int64_t kPositionRawNotAvailable = -(int64_t{1} << 27);  // int28
inline constexpr int64_t kPositionRawMin = kPositionRawNotAvailable + 1;
inline constexpr int64_t kPositionRawMax = (int64_t{1} << 27) - 1;
inline constexpr int64_t kVelocityRawNotAvailable = -(int64_t{1} << 23);  // int24
inline constexpr int64_t kVelocityRawMin = kVelocityRawNotAvailable + 1;
inline constexpr int64_t kVelocityRawMax = (int64_t{1} << 23) - 1;
inline constexpr int64_t kTorqueRawMin = std::numeric_limits<int32_t>::min();
inline constexpr int64_t kTorqueRawMax = std::numeric_limits<int32_t>::max();
inline constexpr int64_t kDeltaRawMin = 1;  // delta valid in (0, 1]
inline constexpr int64_t kDeltaRawMax = 10000;
inline constexpr double kShareScale = 1e4;   ///< raw per unit of a share (LSB 1e-4)
inline constexpr int64_t kShareRawMax = 10000;  // a share is in [0, 1]

// ---------------------------------------------------------------------------
// Field descriptors: one per signal of hil_bench.dbc (a flags field stands for
// the DBC's one-bit signals of its byte).

struct FieldInfo {
  const char* name;    ///< DBC signal name ("Flags" for a flags byte, see bit_names)
  uint8_t start;       ///< first bit, Intel numbering (DBC @1)
  uint8_t length;      ///< bits, 1..32
  bool is_signed;      ///< two's complement (DBC -)
  double scale;        ///< raw per physical unit, an exact power of ten; 1 for integers.
                       ///< DBC factor = 1 / scale, offset 0
  int64_t raw_min;     ///< smallest raw value the protocol allows (DBC min = raw_min / scale)
  int64_t raw_max;     ///< largest (DBC max = raw_max / scale)
  const char* const* bit_names;  ///< flags byte: DBC signal of bit i (one bit, unsigned)
  uint8_t bit_count;             ///< named bits (the others are carried, not described)
  /// raw_min - 1 means "not available" (a physical NaN); DBC VAL_ "NotAvailable".
  bool has_not_available = false;

  constexpr bool is_flags() const { return bit_names != nullptr; }
};

/// A message's fields, in bit order; field 0 is the CRC, field 1 the counter.
struct FieldTable {
  const FieldInfo* fields;
  std::size_t count;

  constexpr std::size_t size() const { return count; }
  constexpr const FieldInfo* begin() const { return fields; }
  constexpr const FieldInfo* end() const { return fields + count; }
  constexpr const FieldInfo& operator[](std::size_t i) const { return fields[i]; }
};

template <std::size_t N>
constexpr FieldTable TableOf(const std::array<FieldInfo, N>& fields) {
  return {fields.data(), N};
}

namespace internal {

/// A physical signal: raw = round(value * scale), two's complement if signed.
constexpr FieldInfo Scaled(const char* name, uint8_t start, uint8_t length, bool is_signed,
                           double scale, int64_t raw_min, int64_t raw_max) {
  return {name, start, length, is_signed, scale, raw_min, raw_max, nullptr, 0};
}
/// A physical signal whose raw value raw_min - 1 says "not available" (NaN).
constexpr FieldInfo ScaledOrNotAvailable(const char* name, uint8_t start, uint8_t length,
                                         double scale, int64_t raw_min, int64_t raw_max) {
  return {name, start, length, true, scale, raw_min, raw_max, nullptr, 0, true};
}
/// An unsigned integer or enum signal, valid in [raw_min, raw_max].
constexpr FieldInfo Integer(const char* name, uint8_t start, uint8_t length, int64_t raw_min,
                            int64_t raw_max) {
  return {name, start, length, false, 1.0, raw_min, raw_max, nullptr, 0};
}
/// A flags byte whose first N bits the DBC names.
template <std::size_t N>
constexpr FieldInfo Flags(uint8_t start, const std::array<const char*, N>& bit_names) {
  return {"Flags", start, 8, false, 1.0, 0, 0xFF, bit_names.data(), static_cast<uint8_t>(N)};
}

inline constexpr FieldInfo kCrcField = Integer("Crc", 0, 8, 0, 0xFF);
inline constexpr FieldInfo kCounterField = Integer("Counter", 8, 4, 0, kCounterModulus - 1);
inline constexpr FieldInfo kVersionField = Integer("ProtocolVersion", 56, 8, 0, 0xFF);

}  // namespace internal

// ---------------------------------------------------------------------------
// State (plant -> firmware), id 0x01, DLC 8. In lockstep the plant sends
// counter = step mod 16.

struct StateMsg {
  double position_rad = 0.0;    // [rad], |x| <= 134.217727; NaN: not available
  double velocity_rad_s = 0.0;  // [rad/s], |x| <= 838.8607; NaN: not available
  uint8_t counter = 0;          // 0..15
};

/// The same State with Position and Velocity left as their raw integers
/// (LSB 1/kPositionScale rad, 1/kVelocityScale rad/s), for a receiver that
/// scales them in its own scalar (the control task: float or Q16 on the MCU,
/// no double arithmetic; double on the host gives exactly StateMsg's values).
struct StateRawMsg {
  int32_t position_raw = 0;  // [1e-6 rad]; kPositionRawNotAvailable: no valid reading
  int32_t velocity_raw = 0;  // [1e-4 rad/s]; kVelocityRawNotAvailable: no valid reading
  uint8_t counter = 0;       // 0..15
};

/// Both readings valid (neither is the "not available" value: the plant's
/// sensor had no valid reading, e.g. NaN).
[[nodiscard]] constexpr bool ReadingsAvailable(const StateRawMsg& s) {
  return s.position_raw != kPositionRawNotAvailable && s.velocity_raw != kVelocityRawNotAvailable;
}

inline constexpr std::array<FieldInfo, 4> kStateFields = {{
    internal::kCrcField,
    internal::kCounterField,
    internal::ScaledOrNotAvailable("Position", 12, 28, kPositionScale, kPositionRawMin,
                                   kPositionRawMax),
    internal::ScaledOrNotAvailable("Velocity", 40, 24, kVelocityScale, kVelocityRawMin,
                                   kVelocityRawMax),
}};

// ---------------------------------------------------------------------------
// Command (firmware -> plant), id 0x02, DLC 8. Byte 7 = StateDigest, byte 0
// (CRC) of the State answered (protocol 2).

/// Firmware flag bits (Command byte 6, FirmwareStatus byte 6).
inline constexpr uint8_t kFwFlagSafeState = 1U << 0;      ///< task is in its safe state (u = 0)
inline constexpr uint8_t kFwFlagStateStale = 1U << 1;     ///< no new State this period
inline constexpr uint8_t kFwFlagInputRejected = 1U << 2;  ///< last State failed supervision/E2E
inline constexpr uint8_t kFwFlagOverrun = 1U << 3;        ///< the period overran its deadline
/// Their DBC signal names, bit 0 first.
inline constexpr std::array<const char*, 4> kFwFlagNames = {
    {"SafeState", "StateStale", "InputRejected", "Overrun"}};

struct CommandMsg {
  double u_Nm = 0.0;         // [N·m], |u| <= 2147.483647
  uint8_t counter = 0;       // 0..15
  uint8_t echo_counter = 0;  // 0..15, counter of the State this command answers
  uint8_t flags = 0;         // kFwFlag* bits
  /// Byte 0 (the E2E CRC) of the State this command answers: with the echo,
  /// the binding of a Command to a State the plant actually sent (protocol 2).
  uint8_t state_digest = 0;
};

/// The same Command with U as its raw integer (LSB 1/kTorqueScale N·m), for
/// a sender that scales u in its own scalar (the control task: math::ToScaled,
/// the integer ToRaw gives on the double, without double arithmetic on the MCU).
/// The sender clamps u_raw to [kTorqueRawMin, kTorqueRawMax] (all of int32).
struct CommandRawMsg {
  int32_t u_raw = 0;         // [1e-6 N·m]
  uint8_t counter = 0;       // 0..15
  uint8_t echo_counter = 0;  // 0..15
  uint8_t flags = 0;         // kFwFlag* bits
  uint8_t state_digest = 0;  // byte 0 of the State answered
};

inline constexpr std::array<FieldInfo, 6> kCommandFields = {{
    internal::kCrcField,
    internal::kCounterField,
    internal::Integer("EchoCounter", 12, 4, 0, kCounterModulus - 1),
    internal::Scaled("U", 16, 32, true, kTorqueScale, kTorqueRawMin, kTorqueRawMax),
    internal::Flags(48, kFwFlagNames),
    internal::Integer("StateDigest", 56, 8, 0, 0xFF),
}};

// ---------------------------------------------------------------------------
// FaultInject (tool -> plant), id 0x03, DLC 6
// mode 0: clear every live override: follow the scenario's delta schedule and
//         its [fault.bus] loss share (delta sent as 1.0, loss share as 0)
// mode 1: override delta with the given value (loss share sent as 0)
// mode 2: override the fault stage's random loss share of State and Command
//         frames (seeded like [fault.bus]; delta sent as 1.0; 0 = no loss)
// delta must be in (0, 1] (raw 1..10000) and the loss share in [0, 1] (raw
// 0..10000) in every mode, else kOutOfRange.

enum class FaultMode : uint8_t {
  kFollowSchedule = 0,
  kOverrideDelta = 1,
  kOverrideLinkLoss = 2,
};

struct FaultInjectMsg {
  FaultMode mode = FaultMode::kFollowSchedule;
  double delta = 1.0;       // actuator effectiveness, (0, 1]; used when mode = kOverrideDelta
  uint8_t counter = 0;      // 0..15
  double loss_share = 0.0;  // [0, 1]; used when mode = kOverrideLinkLoss
};

inline constexpr std::array<FieldInfo, 5> kFaultInjectFields = {{
    internal::kCrcField,
    internal::kCounterField,
    internal::Integer("Mode", 12, 4, 0, static_cast<uint8_t>(FaultMode::kOverrideLinkLoss)),
    internal::Scaled("Delta", 16, 16, false, kDeltaScale, kDeltaRawMin, kDeltaRawMax),
    internal::Scaled("LossShare", 32, 16, false, kShareScale, 0, kShareRawMax),
}};

// ---------------------------------------------------------------------------
// RunControl (plant -> firmware), id 0x04, DLC 8. Bits 48..63: the run's
// nonce (protocol 2), chosen by the plant for each run and sent in its start;
// the firmware accepts a stop only with the nonce of the start it took. The
// period must be > 0 for every command (stop carries the run's period).

enum class RunCommand : uint8_t {
  kStartLockstep = 1,  ///< plant owns time; one period per answered State
  kStartRealTime = 2,  ///< both on their own clocks
  kStop = 3,           ///< end of run
};

struct RunControlMsg {
  RunCommand command = RunCommand::kStop;
  uint32_t period_ns = 0;  // [ns], > 0 (the receiver rejects 0)
  uint8_t counter = 0;     // 0..15
  uint16_t run_nonce = 0;  // the run's nonce (start: chosen by the plant; stop: the same)
};

inline constexpr std::array<FieldInfo, 5> kRunControlFields = {{
    internal::kCrcField,
    internal::kCounterField,
    internal::Integer("RunCommand", 12, 4, static_cast<uint8_t>(RunCommand::kStartLockstep),
                      static_cast<uint8_t>(RunCommand::kStop)),
    internal::Integer("PeriodNs", 16, 32, 1, std::numeric_limits<uint32_t>::max()),
    internal::Integer("RunNonce", 48, 16, 0, 0xFFFF),
}};

// ---------------------------------------------------------------------------
// PlantStatus (plant -> all), id 0x10, DLC 8.

enum class PlantMode : uint8_t {
  kIdle = 0,      ///< waiting for the firmware / before start
  kLockstep = 1,  ///< running, lockstep
  kRealTime = 2,  ///< running, real time
  kStopped = 3,   ///< run finished
};

inline constexpr uint8_t kPlantFlagActuatorSaturated = 1U << 0;  ///< |tau| hit T last period
inline constexpr uint8_t kPlantFlagDeltaOverride = 1U << 1;      ///< a FaultInject override is on
inline constexpr uint8_t kPlantFlagE2eErrors = 1U << 2;          ///< rejected frames seen
inline constexpr uint8_t kPlantFlagCommandTimeout = 1U << 3;  ///< supervision: safe reaction on
/// Their DBC signal names, bit 0 first.
inline constexpr std::array<const char*, 4> kPlantFlagNames = {
    {"ActuatorSaturated", "DeltaOverride", "E2eErrors", "CommandTimeout"}};

struct PlantStatusMsg {
  PlantMode mode = PlantMode::kIdle;
  uint32_t step = 0;                            // control periods integrated so far
  uint8_t flags = 0;                            // kPlantFlag* bits
  uint8_t protocol_version = kProtocolVersion;  // decoded; Encode always sends kProtocolVersion
  uint8_t counter = 0;                          // 0..15
};

inline constexpr std::array<FieldInfo, 6> kPlantStatusFields = {{
    internal::kCrcField,
    internal::kCounterField,
    internal::Integer("Mode", 12, 4, 0, static_cast<uint8_t>(PlantMode::kStopped)),
    internal::Integer("Step", 16, 32, 0, std::numeric_limits<uint32_t>::max()),
    internal::Flags(48, kPlantFlagNames),
    internal::kVersionField,
}};

// ---------------------------------------------------------------------------
// FirmwareStatus (firmware -> all), id 0x11, DLC 8. The counts saturate at
// 65535 (the sender clamps).

enum class TaskState : uint8_t {
  kInit = 0,
  kRunning = 1,
  kSafe = 2,
};

struct FirmwareStatusMsg {
  TaskState task_state = TaskState::kInit;
  uint16_t rejected_frames = 0;                 // frames dropped by E2E/decode since start
  uint16_t overruns = 0;                        // periods that missed their deadline
  uint8_t flags = 0;                            // kFwFlag* bits
  uint8_t protocol_version = kProtocolVersion;  // decoded; Encode always sends kProtocolVersion
  uint8_t counter = 0;                          // 0..15
};

inline constexpr std::array<FieldInfo, 7> kFirmwareStatusFields = {{
    internal::kCrcField,
    internal::kCounterField,
    internal::Integer("TaskState", 12, 4, 0, static_cast<uint8_t>(TaskState::kSafe)),
    internal::Integer("RejectedFrames", 16, 16, 0, std::numeric_limits<uint16_t>::max()),
    internal::Integer("Overruns", 32, 16, 0, std::numeric_limits<uint16_t>::max()),
    internal::Flags(48, kFwFlagNames),
    internal::kVersionField,
}};

// ---------------------------------------------------------------------------
// The message table

/// Static facts about one message, for tools, tests and dispatch.
struct MessageInfo {
  MessageId id;
  uint8_t dlc;
  uint16_t data_id;
  const char* name;   ///< as in hil_bench.dbc
  FieldTable fields;  ///< every signal, in bit order
};

inline constexpr std::array<MessageInfo, 6> kMessages = {{
    {MessageId::kState, 8, kStateDataId, "State", TableOf(kStateFields)},
    {MessageId::kCommand, 8, kCommandDataId, "Command", TableOf(kCommandFields)},
    {MessageId::kFaultInject, 6, kFaultInjectDataId, "FaultInject", TableOf(kFaultInjectFields)},
    {MessageId::kRunControl, 8, kRunControlDataId, "RunControl", TableOf(kRunControlFields)},
    {MessageId::kPlantStatus, 8, kPlantStatusDataId, "PlantStatus", TableOf(kPlantStatusFields)},
    {MessageId::kFirmwareStatus, 8, kFirmwareStatusDataId, "FirmwareStatus",
     TableOf(kFirmwareStatusFields)},
}};

/// Whether an 11-bit id carries one of kMessages (any node): FindMessage(id)
/// != nullptr, without walking the table.
constexpr bool IsKnownMessage(uint32_t can_id) {
  if (can_id > kMaxStandardId) return false;
  switch (static_cast<MessageId>(MessageIdOf(can_id))) {
    case MessageId::kState:
    case MessageId::kCommand:
    case MessageId::kFaultInject:
    case MessageId::kRunControl:
    case MessageId::kPlantStatus:
    case MessageId::kFirmwareStatus:
      return true;
  }
  return false;
}

/// The message an 11-bit id carries (any node), or nullptr if none.
constexpr const MessageInfo* FindMessage(uint32_t can_id) {
  if (can_id > kMaxStandardId) return nullptr;
  for (const MessageInfo& info : kMessages) {
    if (static_cast<uint8_t>(info.id) == MessageIdOf(can_id)) return &info;
  }
  return nullptr;
}

}  // namespace hil::protocol
