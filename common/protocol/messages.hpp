// Copyright the hil_bench authors.
//
// The bench's CAN messages: one definition for the firmware, the plant
// emulator, hil-sim and the tools. hil_bench.dbc describes the same frames for
// cantools/SavvyCAN/Wireshark, and tests/protocol/dbc_agreement_test.cpp keeps
// the two in agreement. docs/protocol.md has the tables and the lockstep
// handshake.
//
// Identifier (11 bits): id = message_id << 4 | node_id, message_id 7 bits,
// node_id 4 bits (0..15). Lower id wins arbitration, so the control path
// (State, Command) has the lowest message ids.
//
// Layout: little-endian (Intel) bit numbering, bit n is bit (n % 8) of byte
// n / 8. Every frame starts with byte 0 = E2E CRC and bits 8..11 = counter
// (e2e.hpp). Physical value = raw * LSB; encoding rounds to nearest (ties away
// from zero) and saturates at the field's limits, reporting it; decoding
// divides the integer raw value by the exact power of ten 1/LSB, one correctly
// rounded IEEE operation, so every platform decodes to the same bits.
//
// The bit positions live in one place: each message's field table (kStateFields
// ... kFirmwareStatusFields, reachable through kMessages). Encode, Decode and
// Quantize of every message are the same three generic routines
// (internal::EncodeMessage, DecodeMessage, QuantizeMessage) walking that table
// together with the message's members (internal::Layout<Msg>::Members).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <tuple>
#include <type_traits>
#include <utility>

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

/// What an encoder did with the values it was given.
enum class EncodeStatus : uint8_t {
  kOk = 0,
  kSaturated = 1,  ///< a value was outside its field and was clamped to the limit
  kNotFinite = 2,  ///< a value was NaN/inf; sent as the field's "not available" value where
                   ///< it has one (Position, Velocity), else 0 (or the low limit)
  kBadNode = 3,    ///< node id > 15: nothing was written
};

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

/// The message an 11-bit id carries (any node), or nullptr if none.
constexpr const MessageInfo* FindMessage(uint32_t can_id) {
  if (can_id > kMaxStandardId) return nullptr;
  for (const MessageInfo& info : kMessages) {
    if (static_cast<uint8_t>(info.id) == MessageIdOf(can_id)) return &info;
  }
  return nullptr;
}

// ---------------------------------------------------------------------------
// The codec: generic field helpers and the three routines every message uses.

namespace internal {

struct Raw {
  int64_t value;
  EncodeStatus status;
};

/// round(physical * scale), clamped to [min, max]; NaN -> clamp(0).
inline Raw ToRaw(double physical, double scale, int64_t min, int64_t max) {
  if (!std::isfinite(physical)) {
    const int64_t zero = 0 < min ? min : (0 > max ? max : 0);
    return {zero, EncodeStatus::kNotFinite};
  }
  const double scaled = std::round(physical * scale);
  if (scaled < static_cast<double>(min)) return {min, EncodeStatus::kSaturated};
  if (scaled > static_cast<double>(max)) return {max, EncodeStatus::kSaturated};
  return {static_cast<int64_t>(scaled), EncodeStatus::kOk};
}

constexpr double FromRaw(int64_t raw, double scale) { return static_cast<double>(raw) / scale; }

constexpr EncodeStatus Worse(EncodeStatus a, EncodeStatus b) {
  return static_cast<uint8_t>(a) >= static_cast<uint8_t>(b) ? a : b;
}

constexpr uint64_t LoadLe(const CanFrame& frame) { return PayloadWord(frame); }

constexpr void StoreLe(uint64_t word, CanFrame& frame) { StorePayloadWord(word, frame); }

constexpr uint64_t Mask(unsigned length) {
  return length >= 64 ? ~uint64_t{0} : ((uint64_t{1} << length) - 1U);
}

// The helpers below take a field as a type (FieldAt<Layout, I>), so that each
// instantiation sees the field's start, length, scale and limits as constants:
// the bit positions come from the table and still compile to the fixed shifts
// and masks a hand-written codec would have (also at -Os on the MCU).

/// Field I of a message's table, as a type.
template <typename L, std::size_t I>
struct FieldAt {
  static constexpr FieldInfo kField = L::kInfo.fields[I];
};

/// The field's raw value: zero-extended, or sign-extended (two's complement)
/// without implementation-defined shifts.
template <typename Field>
constexpr int64_t GetRaw(uint64_t word) {
  constexpr FieldInfo kF = Field::kField;
  const uint64_t u = (word >> kF.start) & Mask(kF.length);
  if constexpr (!kF.is_signed) {
    return static_cast<int64_t>(u);
  } else {
    constexpr uint64_t kSign = uint64_t{1} << (kF.length - 1U);
    return u >= kSign ? static_cast<int64_t>(u - kSign) - static_cast<int64_t>(kSign)
                      : static_cast<int64_t>(u);
  }
}

/// Writes raw into the field, two's complement, masked to its length.
template <typename Field>
constexpr void PutRaw(uint64_t& word, int64_t raw) {
  constexpr FieldInfo kF = Field::kField;
  constexpr uint64_t kMask = Mask(kF.length);
  word = (word & ~(kMask << kF.start)) | ((static_cast<uint64_t>(raw) & kMask) << kF.start);
}

template <typename Field>
constexpr bool InRange(uint64_t word) {
  const int64_t raw = GetRaw<Field>(word);
  if (Field::kField.has_not_available && raw == Field::kField.raw_min - 1) return true;
  return raw >= Field::kField.raw_min && raw <= Field::kField.raw_max;
}

/// The raw value a physical value is sent as: ToRaw, or "not available" for
/// a NaN/inf where the field has it.
template <typename Field>
inline Raw FieldRaw(double value) {
  constexpr FieldInfo kF = Field::kField;
  if constexpr (kF.has_not_available) {
    if (!std::isfinite(value)) return {kF.raw_min - 1, EncodeStatus::kNotFinite};
  }
  return ToRaw(value, kF.scale, kF.raw_min, kF.raw_max);
}

/// The physical value of a raw one: raw / scale, NaN for "not available".
template <typename Field>
constexpr double FieldValue(int64_t raw) {
  constexpr FieldInfo kF = Field::kField;
  if constexpr (kF.has_not_available) {
    if (raw == kF.raw_min - 1) return std::numeric_limits<double>::quiet_NaN();
  }
  return FromRaw(raw, kF.scale);
}

// One member <-> one field. A double is a physical value (rounded, saturated
// at the field's limits); an integer or enum is its raw value, masked to the
// field on send (the receiver's range check rejects what the protocol forbids).

template <typename Field>
inline EncodeStatus PutMember(uint64_t& word, Field /*field*/, double value) {
  const Raw raw = FieldRaw<Field>(value);
  PutRaw<Field>(word, raw.value);
  return raw.status;
}
template <typename Field, typename T>
constexpr EncodeStatus PutMember(uint64_t& word, Field /*field*/, T value) {
  PutRaw<Field>(word, static_cast<int64_t>(value));
  return EncodeStatus::kOk;
}

template <typename Field>
constexpr void GetMember(uint64_t word, Field /*field*/, double& value) {
  value = FieldValue<Field>(GetRaw<Field>(word));
}
template <typename Field, typename T>
constexpr void GetMember(uint64_t word, Field /*field*/, T& value) {
  value = static_cast<T>(GetRaw<Field>(word));
}

/// What the receiver will decode: a double is quantized, an integer is masked
/// to its field (counters mod 16), an enum is left as it is (an unknown value
/// is rejected by the receiver, not mapped to another).
template <typename Field>
inline void QuantizeMember(Field /*field*/, double& value, EncodeStatus& status) {
  const Raw raw = FieldRaw<Field>(value);
  status = Worse(status, raw.status);
  value = FieldValue<Field>(raw.value);
}
template <typename Field, typename T>
constexpr void QuantizeMember(Field /*field*/, T& value, EncodeStatus& /*status*/) {
  if constexpr (!std::is_enum_v<T>) {
    value = static_cast<T>(static_cast<uint64_t>(value) & Mask(Field::kField.length));
  }
}

constexpr std::size_t IndexOf(MessageId id) {
  for (std::size_t i = 0; i < kMessages.size(); ++i) {
    if (kMessages[i].id == id) return i;
  }
  return kMessages.size();
}

/// Which message a struct is, and which member goes with which field:
/// Members(msg) lists the members for fields 1.. of the table (field 0 is the
/// CRC). ToWire: what the sender fixes before sending (Encode, Quantize);
/// FromWire: what the receiver derives after decoding.
template <typename Msg>
struct Layout {};  // specialised for each message struct below

template <MessageId Id>
struct LayoutOf {
  static constexpr const MessageInfo& kInfo = kMessages[IndexOf(Id)];
  template <typename Msg>
  static constexpr void ToWire(Msg& /*msg*/) {}
  template <typename Msg>
  static constexpr void FromWire(Msg& /*msg*/) {}
};

template <>
struct Layout<StateMsg> : LayoutOf<MessageId::kState> {
  template <typename M>
  static constexpr auto Members(M& m) {
    return std::tie(m.counter, m.position_rad, m.velocity_rad_s);
  }
};

template <>
struct Layout<StateRawMsg> : LayoutOf<MessageId::kState> {
  template <typename M>
  static constexpr auto Members(M& m) {
    return std::tie(m.counter, m.position_raw, m.velocity_raw);
  }
};

template <>
struct Layout<CommandMsg> : LayoutOf<MessageId::kCommand> {
  template <typename M>
  static constexpr auto Members(M& m) {
    return std::tie(m.counter, m.echo_counter, m.u_Nm, m.flags, m.state_digest);
  }
};

template <>
struct Layout<CommandRawMsg> : LayoutOf<MessageId::kCommand> {
  template <typename M>
  static constexpr auto Members(M& m) {
    return std::tie(m.counter, m.echo_counter, m.u_raw, m.flags, m.state_digest);
  }
};

template <>
struct Layout<FaultInjectMsg> : LayoutOf<MessageId::kFaultInject> {
  template <typename M>
  static constexpr auto Members(M& m) {
    return std::tie(m.counter, m.mode, m.delta, m.loss_share);
  }
  /// Mode kFollowSchedule sends (and decodes as) delta 1.0, no fault, so that
  /// every valid frame has delta in (0, 1].
  static constexpr void ToWire(FaultInjectMsg& m) {
    if (m.mode != FaultMode::kOverrideDelta) m.delta = 1.0;
    if (m.mode != FaultMode::kOverrideLinkLoss) m.loss_share = 0.0;
  }
  static constexpr void FromWire(FaultInjectMsg& m) { ToWire(m); }
};

template <>
struct Layout<RunControlMsg> : LayoutOf<MessageId::kRunControl> {
  template <typename M>
  static constexpr auto Members(M& m) {
    return std::tie(m.counter, m.command, m.period_ns, m.run_nonce);
  }
};

/// Status messages always send the sender's kProtocolVersion.
template <MessageId Id>
struct StatusLayoutOf : LayoutOf<Id> {
  template <typename Msg>
  static constexpr void ToWire(Msg& m) {
    m.protocol_version = kProtocolVersion;
  }
};

template <>
struct Layout<PlantStatusMsg> : StatusLayoutOf<MessageId::kPlantStatus> {
  template <typename M>
  static constexpr auto Members(M& m) {
    return std::tie(m.counter, m.mode, m.step, m.flags, m.protocol_version);
  }
};

template <>
struct Layout<FirmwareStatusMsg> : StatusLayoutOf<MessageId::kFirmwareStatus> {
  template <typename M>
  static constexpr auto Members(M& m) {
    return std::tie(m.counter, m.task_state, m.rejected_frames, m.overruns, m.flags,
                    m.protocol_version);
  }
};

/// Enables the public codec for the message structs (those with a Layout).
template <typename Msg>
using IfMessage = std::void_t<decltype(Layout<Msg>::kInfo)>;

template <typename L, typename Members, typename F, std::size_t... I>
constexpr void ForEachFieldOf(Members& members, F& f, std::index_sequence<I...> /*indices*/) {
  (f(FieldAt<L, I + 1>{}, std::get<I>(members)), ...);
}

/// Calls f(field, member) for every member with its field (fields 1..; field
/// is a FieldAt<L, i>, its FieldInfo decltype(field)::kField).
template <typename Msg, typename F>
constexpr void ForEachField(Msg& msg, F&& f) {
  using L = Layout<std::remove_const_t<Msg>>;
  auto members = L::Members(msg);
  constexpr std::size_t kCount = std::tuple_size_v<decltype(members)>;
  static_assert(kCount + 1 == L::kInfo.fields.size(),
                "Layout::Members must name one member per field after the CRC");
  ForEachFieldOf<L>(members, f, std::make_index_sequence<kCount>{});
}

/// Starts a frame of message L: id, DLC, zeroed data.
template <typename L>
constexpr bool Begin(uint8_t node_id, CanFrame& frame) {
  if (node_id > kMaxNodeId) return false;
  frame.id = MakeCanId(L::kInfo.id, node_id);
  frame.dlc = L::kInfo.dlc;
  frame.data = {};
  frame.rx_timestamp_ns = 0;
  return true;
}

/// Checks id (any node), DLC and CRC of message L; on success loads the payload word.
template <typename L>
constexpr DecodeStatus Open(const CanFrame& frame, uint64_t& word) {
  constexpr MessageId kId = L::kInfo.id;
  constexpr uint8_t kDlc = L::kInfo.dlc;
  if (frame.id > kMaxStandardId || MessageIdOf(frame.id) != static_cast<uint8_t>(kId)) {
    return DecodeStatus::kUnknownId;
  }
  if (frame.dlc != kDlc) return DecodeStatus::kBadLength;
  if (!E2eCrcMatches(L::kInfo.data_id, frame)) return DecodeStatus::kBadCrc;
  word = LoadLe(frame);
  if constexpr (kDlc < 8) word &= Mask(8U * kDlc);  // bytes past the DLC are don't-care
  return DecodeStatus::kOk;
}

template <typename Msg>
EncodeStatus EncodeMessage(const Msg& in, uint8_t node_id, CanFrame& frame) {
  using L = Layout<Msg>;
  if (!Begin<L>(node_id, frame)) return EncodeStatus::kBadNode;
  Msg msg = in;
  L::ToWire(msg);
  uint64_t word = 0;
  EncodeStatus status = EncodeStatus::kOk;
  ForEachField(msg, [&](auto field, const auto& member) {
    status = Worse(status, PutMember(word, field, member));
  });
  // Counter (again) and CRC last, in the word: the frame is stored once.
  StoreLe(E2eProtectWord(L::kInfo.data_id, msg.counter, word, L::kInfo.dlc), frame);
  return status;
}

/// Checks id, DLC, CRC, then every field's range; writes out only on kOk.
template <typename Msg>
DecodeStatus DecodeMessage(const CanFrame& frame, Msg& out) {
  using L = Layout<Msg>;
  uint64_t word = 0;
  const DecodeStatus status = Open<L>(frame, word);
  if (status != DecodeStatus::kOk) return status;
  Msg msg{};
  bool in_range = true;  // the CRC field (0) is always in range
  ForEachField(msg, [&](auto field, const auto& /*member*/) {
    in_range = in_range && InRange<decltype(field)>(word);
  });
  if (!in_range) return DecodeStatus::kOutOfRange;
  ForEachField(msg, [&](auto field, auto& member) { GetMember(word, field, member); });
  L::FromWire(msg);
  out = msg;
  return DecodeStatus::kOk;
}

template <typename Msg>
Msg QuantizeMessage(const Msg& in, EncodeStatus* status) {
  using L = Layout<Msg>;
  Msg msg = in;
  L::ToWire(msg);
  EncodeStatus worst = EncodeStatus::kOk;
  ForEachField(msg, [&](auto field, auto& member) { QuantizeMember(field, member, worst); });
  if (status != nullptr) *status = worst;
  return msg;
}

}  // namespace internal

// ---------------------------------------------------------------------------
// The public codec, for every message struct above (StateMsg ... FirmwareStatusMsg).
//
// Encode builds the frame (id for node_id, DLC, fields, counter mod 16, CRC)
// and says whether a value was saturated or not finite; kBadNode writes
// nothing. Reserved bits are sent 0 and ignored on receive; mode
// kFollowSchedule sends delta 1.0 whatever msg.delta is; status messages
// always send kProtocolVersion. Decode checks, in this order, id (any node),
// DLC, CRC and the fields' ranges (unknown enum values, delta outside (0, 1],
// period 0) and writes msg only on kOk; a status frame of another protocol
// version decodes (the receiver decides what to do about it). Quantize gives
// exactly what the receiver will decode, without building a frame.

template <typename Msg, typename = internal::IfMessage<Msg>>
[[nodiscard]] EncodeStatus Encode(const Msg& msg, uint8_t node_id, CanFrame& frame) {
  return internal::EncodeMessage(msg, node_id, frame);
}

template <typename Msg, typename = internal::IfMessage<Msg>>
[[nodiscard]] DecodeStatus Decode(const CanFrame& frame, Msg& msg) {
  return internal::DecodeMessage(frame, msg);
}

template <typename Msg, typename = internal::IfMessage<Msg>>
Msg Quantize(const Msg& msg, EncodeStatus* status = nullptr) {
  return internal::QuantizeMessage(msg, status);
}

/// Decodes a frame of message type Msg and runs the stream's counter check:
/// the one call a receiver needs. msg is written only for new data
/// (IsNewData(result)).
template <typename Msg>
[[nodiscard]] E2eResult Receive(const CanFrame& frame, E2eChecker& checker, Msg& msg) {
  Msg decoded{};
  const DecodeStatus status = Decode(frame, decoded);
  const E2eResult result = checker.Check(status, frame);
  if (IsNewData(result)) msg = decoded;
  return result;
}

}  // namespace hil::protocol
