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
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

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

/// Static facts about one message, for tools, tests and dispatch.
struct MessageInfo {
  MessageId id;
  uint8_t dlc;
  uint16_t data_id;
  const char* name;  ///< as in hil_bench.dbc
};

inline constexpr std::array<MessageInfo, 6> kMessages = {{
    {MessageId::kState, 8, kStateDataId, "State"},
    {MessageId::kCommand, 8, kCommandDataId, "Command"},
    {MessageId::kFaultInject, 4, kFaultInjectDataId, "FaultInject"},
    {MessageId::kRunControl, 8, kRunControlDataId, "RunControl"},
    {MessageId::kPlantStatus, 8, kPlantStatusDataId, "PlantStatus"},
    {MessageId::kFirmwareStatus, 8, kFirmwareStatusDataId, "FirmwareStatus"},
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
// Scaling (raw integer <-> physical). Scales are exact powers of ten.

inline constexpr double kPositionScale = 1e6;  ///< raw per rad (LSB 1e-6 rad)
inline constexpr double kVelocityScale = 1e4;  ///< raw per rad/s (LSB 1e-4 rad/s)
inline constexpr double kTorqueScale = 1e6;    ///< raw per N·m (LSB 1e-6 N·m)
inline constexpr double kDeltaScale = 1e4;     ///< raw per unit of delta (LSB 1e-4)

inline constexpr int64_t kPositionRawMin = -(int64_t{1} << 27);  // int28
inline constexpr int64_t kPositionRawMax = (int64_t{1} << 27) - 1;
inline constexpr int64_t kVelocityRawMin = -(int64_t{1} << 23);  // int24
inline constexpr int64_t kVelocityRawMax = (int64_t{1} << 23) - 1;
inline constexpr int64_t kTorqueRawMin = std::numeric_limits<int32_t>::min();
inline constexpr int64_t kTorqueRawMax = std::numeric_limits<int32_t>::max();
inline constexpr int64_t kDeltaRawMin = 1;  // delta valid in (0, 1]
inline constexpr int64_t kDeltaRawMax = 10000;

/// What an encoder did with the values it was given.
enum class EncodeStatus : uint8_t {
  kOk = 0,
  kSaturated = 1,  ///< a value was outside its field and was clamped to the limit
  kNotFinite = 2,  ///< a value was NaN/inf; 0 (or the low limit) was sent instead
  kBadNode = 3,    ///< node id > 15: nothing was written
};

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

constexpr uint64_t LoadLe(const CanFrame& frame) {
  uint64_t word = 0;
  for (int i = 7; i >= 0; --i) word = (word << 8) | frame.data[static_cast<std::size_t>(i)];
  return word;
}

constexpr void StoreLe(uint64_t word, CanFrame& frame) {
  for (std::size_t i = 0; i < 8; ++i) {
    frame.data[i] = static_cast<uint8_t>(word & 0xFFU);
    word >>= 8;
  }
}

constexpr uint64_t Mask(unsigned length) {
  return length >= 64 ? ~uint64_t{0} : ((uint64_t{1} << length) - 1U);
}

constexpr uint64_t GetUnsigned(uint64_t word, unsigned start, unsigned length) {
  return (word >> start) & Mask(length);
}

/// Two's-complement field, sign-extended without implementation-defined shifts.
constexpr int64_t GetSigned(uint64_t word, unsigned start, unsigned length) {
  const uint64_t u = GetUnsigned(word, start, length);
  const uint64_t sign = uint64_t{1} << (length - 1U);
  return u >= sign ? static_cast<int64_t>(u - sign) - static_cast<int64_t>(sign)
                   : static_cast<int64_t>(u);
}

constexpr void Put(uint64_t& word, unsigned start, unsigned length, uint64_t value) {
  word = (word & ~(Mask(length) << start)) | ((value & Mask(length)) << start);
}

constexpr void PutSigned(uint64_t& word, unsigned start, unsigned length, int64_t value) {
  Put(word, start, length, static_cast<uint64_t>(value));  // two's complement, masked
}

/// Starts a frame: id, DLC, zeroed data.
constexpr bool Begin(MessageId message, uint8_t node_id, uint8_t dlc, CanFrame& frame) {
  if (node_id > kMaxNodeId) return false;
  frame.id = MakeCanId(message, node_id);
  frame.dlc = dlc;
  frame.data = {};
  frame.rx_timestamp_ns = 0;
  return true;
}

/// Writes the payload word, then counter and CRC.
constexpr void Finish(uint64_t word, uint16_t data_id, uint8_t counter, CanFrame& frame) {
  StoreLe(word, frame);
  E2eProtect(data_id, counter, frame);
}

/// Checks id (any node), DLC and CRC; on success loads the payload word.
constexpr DecodeStatus Open(const CanFrame& frame, MessageId message, uint8_t dlc, uint16_t data_id,
                            uint64_t& word) {
  if (frame.id > kMaxStandardId || MessageIdOf(frame.id) != static_cast<uint8_t>(message)) {
    return DecodeStatus::kUnknownId;
  }
  if (frame.dlc != dlc) return DecodeStatus::kBadLength;
  if (!E2eCrcMatches(data_id, frame)) return DecodeStatus::kBadCrc;
  word = LoadLe(frame);
  if (dlc < 8) word &= Mask(8U * dlc);  // bytes past the DLC are don't-care
  return DecodeStatus::kOk;
}

}  // namespace internal

// ---------------------------------------------------------------------------
// State (plant -> firmware), id 0x01, DLC 8
//   0..7 CRC | 8..11 counter | 12..39 position int28 [1e-6 rad] | 40..63 velocity int24 [1e-4
//   rad/s]
// In lockstep the plant sends counter = step mod 16.

struct StateMsg {
  double position_rad = 0.0;    // [rad], |x| <= 134.217727
  double velocity_rad_s = 0.0;  // [rad/s], |x| <= 838.8607
  uint8_t counter = 0;          // 0..15
};

/// The message exactly as the receiver will decode it (the bus's quantization
/// and saturation, no frame built). Counter is taken mod 16.
inline StateMsg Quantize(const StateMsg& msg, EncodeStatus* status = nullptr) {
  const internal::Raw x =
      internal::ToRaw(msg.position_rad, kPositionScale, kPositionRawMin, kPositionRawMax);
  const internal::Raw v =
      internal::ToRaw(msg.velocity_rad_s, kVelocityScale, kVelocityRawMin, kVelocityRawMax);
  if (status != nullptr) *status = internal::Worse(x.status, v.status);
  return {internal::FromRaw(x.value, kPositionScale), internal::FromRaw(v.value, kVelocityScale),
          static_cast<uint8_t>(msg.counter & 0x0FU)};
}

[[nodiscard]] inline EncodeStatus Encode(const StateMsg& msg, uint8_t node_id, CanFrame& frame) {
  if (!internal::Begin(MessageId::kState, node_id, 8, frame)) return EncodeStatus::kBadNode;
  const internal::Raw x =
      internal::ToRaw(msg.position_rad, kPositionScale, kPositionRawMin, kPositionRawMax);
  const internal::Raw v =
      internal::ToRaw(msg.velocity_rad_s, kVelocityScale, kVelocityRawMin, kVelocityRawMax);
  uint64_t word = 0;
  internal::PutSigned(word, 12, 28, x.value);
  internal::PutSigned(word, 40, 24, v.value);
  internal::Finish(word, kStateDataId, msg.counter, frame);
  return internal::Worse(x.status, v.status);
}

[[nodiscard]] inline DecodeStatus Decode(const CanFrame& frame, StateMsg& msg) {
  uint64_t word = 0;
  const DecodeStatus status = internal::Open(frame, MessageId::kState, 8, kStateDataId, word);
  if (status != DecodeStatus::kOk) return status;
  msg.counter = static_cast<uint8_t>(internal::GetUnsigned(word, 8, 4));
  msg.position_rad = internal::FromRaw(internal::GetSigned(word, 12, 28), kPositionScale);
  msg.velocity_rad_s = internal::FromRaw(internal::GetSigned(word, 40, 24), kVelocityScale);
  return DecodeStatus::kOk;
}

// ---------------------------------------------------------------------------
// Command (firmware -> plant), id 0x02, DLC 8
//   0..7 CRC | 8..11 counter | 12..15 echo (counter of the State answered)
//   16..47 u int32 [1e-6 N·m] | 48..55 firmware flags | 56..63 reserved (sent 0, ignored)

/// Firmware flag bits (Command byte 6, FirmwareStatus byte 6).
inline constexpr uint8_t kFwFlagSafeState = 1U << 0;      ///< task is in its safe state (u = 0)
inline constexpr uint8_t kFwFlagStateStale = 1U << 1;     ///< no new State this period
inline constexpr uint8_t kFwFlagInputRejected = 1U << 2;  ///< last State failed supervision/E2E
inline constexpr uint8_t kFwFlagOverrun = 1U << 3;        ///< the period overran its deadline

struct CommandMsg {
  double u_Nm = 0.0;         // [N·m], |u| <= 2147.483647
  uint8_t counter = 0;       // 0..15
  uint8_t echo_counter = 0;  // 0..15, counter of the State this command answers
  uint8_t flags = 0;         // kFwFlag* bits
};

inline CommandMsg Quantize(const CommandMsg& msg, EncodeStatus* status = nullptr) {
  const internal::Raw u = internal::ToRaw(msg.u_Nm, kTorqueScale, kTorqueRawMin, kTorqueRawMax);
  if (status != nullptr) *status = u.status;
  return {internal::FromRaw(u.value, kTorqueScale), static_cast<uint8_t>(msg.counter & 0x0FU),
          static_cast<uint8_t>(msg.echo_counter & 0x0FU), msg.flags};
}

[[nodiscard]] inline EncodeStatus Encode(const CommandMsg& msg, uint8_t node_id, CanFrame& frame) {
  if (!internal::Begin(MessageId::kCommand, node_id, 8, frame)) return EncodeStatus::kBadNode;
  const internal::Raw u = internal::ToRaw(msg.u_Nm, kTorqueScale, kTorqueRawMin, kTorqueRawMax);
  uint64_t word = 0;
  internal::Put(word, 12, 4, msg.echo_counter);
  internal::PutSigned(word, 16, 32, u.value);
  internal::Put(word, 48, 8, msg.flags);
  internal::Finish(word, kCommandDataId, msg.counter, frame);
  return u.status;
}

[[nodiscard]] inline DecodeStatus Decode(const CanFrame& frame, CommandMsg& msg) {
  uint64_t word = 0;
  const DecodeStatus status = internal::Open(frame, MessageId::kCommand, 8, kCommandDataId, word);
  if (status != DecodeStatus::kOk) return status;
  msg.counter = static_cast<uint8_t>(internal::GetUnsigned(word, 8, 4));
  msg.echo_counter = static_cast<uint8_t>(internal::GetUnsigned(word, 12, 4));
  msg.u_Nm = internal::FromRaw(internal::GetSigned(word, 16, 32), kTorqueScale);
  msg.flags = static_cast<uint8_t>(internal::GetUnsigned(word, 48, 8));
  return DecodeStatus::kOk;  // byte 7 is reserved: ignored on receive
}

// ---------------------------------------------------------------------------
// FaultInject (tool -> plant), id 0x03, DLC 4
//   0..7 CRC | 8..11 counter | 12..15 mode | 16..31 delta uint16 [1e-4]
// mode 0: clear the override, follow the scenario's delta schedule (delta sent
//         as 1.0, decoded as 1.0 whatever it was)
// mode 1: override delta with the given value
// delta must be in (0, 1] (raw 1..10000) in both modes, else kOutOfRange.

enum class FaultMode : uint8_t {
  kFollowSchedule = 0,
  kOverrideDelta = 1,
};

struct FaultInjectMsg {
  FaultMode mode = FaultMode::kFollowSchedule;
  double delta = 1.0;   // actuator effectiveness, (0, 1]; used when mode = kOverrideDelta
  uint8_t counter = 0;  // 0..15
};

inline FaultInjectMsg Quantize(const FaultInjectMsg& msg, EncodeStatus* status = nullptr) {
  if (msg.mode != FaultMode::kOverrideDelta) {
    if (status != nullptr) *status = EncodeStatus::kOk;
    return {msg.mode, 1.0, static_cast<uint8_t>(msg.counter & 0x0FU)};
  }
  const internal::Raw d = internal::ToRaw(msg.delta, kDeltaScale, kDeltaRawMin, kDeltaRawMax);
  if (status != nullptr) *status = d.status;
  return {msg.mode, internal::FromRaw(d.value, kDeltaScale),
          static_cast<uint8_t>(msg.counter & 0x0FU)};
}

/// In mode kFollowSchedule the delta field is sent as 1.0 (no fault) whatever
/// msg.delta is, so every valid frame has delta in (0, 1].
[[nodiscard]] inline EncodeStatus Encode(const FaultInjectMsg& msg, uint8_t node_id,
                                         CanFrame& frame) {
  if (!internal::Begin(MessageId::kFaultInject, node_id, 4, frame)) {
    return EncodeStatus::kBadNode;
  }
  internal::Raw d{kDeltaRawMax, EncodeStatus::kOk};
  if (msg.mode == FaultMode::kOverrideDelta) {
    d = internal::ToRaw(msg.delta, kDeltaScale, kDeltaRawMin, kDeltaRawMax);
  }
  uint64_t word = 0;
  internal::Put(word, 12, 4, static_cast<uint8_t>(msg.mode));
  internal::Put(word, 16, 16, static_cast<uint64_t>(d.value));
  internal::Finish(word, kFaultInjectDataId, msg.counter, frame);
  return d.status;
}

[[nodiscard]] inline DecodeStatus Decode(const CanFrame& frame, FaultInjectMsg& msg) {
  uint64_t word = 0;
  const DecodeStatus status =
      internal::Open(frame, MessageId::kFaultInject, 4, kFaultInjectDataId, word);
  if (status != DecodeStatus::kOk) return status;
  const uint64_t mode = internal::GetUnsigned(word, 12, 4);
  const int64_t raw = static_cast<int64_t>(internal::GetUnsigned(word, 16, 16));
  if (mode > static_cast<uint8_t>(FaultMode::kOverrideDelta)) return DecodeStatus::kOutOfRange;
  if (raw < kDeltaRawMin || raw > kDeltaRawMax) return DecodeStatus::kOutOfRange;
  msg.counter = static_cast<uint8_t>(internal::GetUnsigned(word, 8, 4));
  msg.mode = static_cast<FaultMode>(mode);
  msg.delta = mode == 0 ? 1.0 : internal::FromRaw(raw, kDeltaScale);
  return DecodeStatus::kOk;
}

// ---------------------------------------------------------------------------
// RunControl (plant -> firmware), id 0x04, DLC 8
//   0..7 CRC | 8..11 counter | 12..15 command | 16..47 control period uint32 [ns]
//   48..63 reserved (sent 0, ignored)
// The period must be > 0 for every command (stop carries the run's period).

enum class RunCommand : uint8_t {
  kStartLockstep = 1,  ///< plant owns time; one period per answered State
  kStartRealTime = 2,  ///< both on their own clocks
  kStop = 3,           ///< end of run
};

struct RunControlMsg {
  RunCommand command = RunCommand::kStop;
  uint32_t period_ns = 0;  // [ns], > 0 (the receiver rejects 0)
  uint8_t counter = 0;     // 0..15
};

[[nodiscard]] inline EncodeStatus Encode(const RunControlMsg& msg, uint8_t node_id,
                                         CanFrame& frame) {
  if (!internal::Begin(MessageId::kRunControl, node_id, 8, frame)) {
    return EncodeStatus::kBadNode;
  }
  uint64_t word = 0;
  internal::Put(word, 12, 4, static_cast<uint8_t>(msg.command));
  internal::Put(word, 16, 32, msg.period_ns);
  internal::Finish(word, kRunControlDataId, msg.counter, frame);
  return EncodeStatus::kOk;
}

[[nodiscard]] inline DecodeStatus Decode(const CanFrame& frame, RunControlMsg& msg) {
  uint64_t word = 0;
  const DecodeStatus status =
      internal::Open(frame, MessageId::kRunControl, 8, kRunControlDataId, word);
  if (status != DecodeStatus::kOk) return status;
  const uint64_t command = internal::GetUnsigned(word, 12, 4);
  const auto period = static_cast<uint32_t>(internal::GetUnsigned(word, 16, 32));
  if (command < static_cast<uint8_t>(RunCommand::kStartLockstep) ||
      command > static_cast<uint8_t>(RunCommand::kStop)) {
    return DecodeStatus::kOutOfRange;
  }
  if (period == 0) return DecodeStatus::kOutOfRange;
  msg.counter = static_cast<uint8_t>(internal::GetUnsigned(word, 8, 4));
  msg.command = static_cast<RunCommand>(command);
  msg.period_ns = period;
  return DecodeStatus::kOk;
}

// ---------------------------------------------------------------------------
// PlantStatus (plant -> all), id 0x10, DLC 8
//   0..7 CRC | 8..11 counter | 12..15 mode | 16..47 step uint32 | 48..55 flags
//   56..63 protocol version

enum class PlantMode : uint8_t {
  kIdle = 0,      ///< waiting for the firmware / before start
  kLockstep = 1,  ///< running, lockstep
  kRealTime = 2,  ///< running, real time
  kStopped = 3,   ///< run finished
};

inline constexpr uint8_t kPlantFlagActuatorSaturated = 1U << 0;  ///< |tau| hit T last period
inline constexpr uint8_t kPlantFlagDeltaOverride = 1U << 1;      ///< a FaultInject override is on
inline constexpr uint8_t kPlantFlagE2eErrors = 1U << 2;          ///< rejected frames seen

struct PlantStatusMsg {
  PlantMode mode = PlantMode::kIdle;
  uint32_t step = 0;                            // control periods integrated so far
  uint8_t flags = 0;                            // kPlantFlag* bits
  uint8_t protocol_version = kProtocolVersion;  // decoded; Encode always sends kProtocolVersion
  uint8_t counter = 0;                          // 0..15
};

[[nodiscard]] inline EncodeStatus Encode(const PlantStatusMsg& msg, uint8_t node_id,
                                         CanFrame& frame) {
  if (!internal::Begin(MessageId::kPlantStatus, node_id, 8, frame)) {
    return EncodeStatus::kBadNode;
  }
  uint64_t word = 0;
  internal::Put(word, 12, 4, static_cast<uint8_t>(msg.mode));
  internal::Put(word, 16, 32, msg.step);
  internal::Put(word, 48, 8, msg.flags);
  internal::Put(word, 56, 8, kProtocolVersion);
  internal::Finish(word, kPlantStatusDataId, msg.counter, frame);
  return EncodeStatus::kOk;
}

/// A frame of another protocol version decodes (its version is in the
/// message); the receiver decides what to do about it.
[[nodiscard]] inline DecodeStatus Decode(const CanFrame& frame, PlantStatusMsg& msg) {
  uint64_t word = 0;
  const DecodeStatus status =
      internal::Open(frame, MessageId::kPlantStatus, 8, kPlantStatusDataId, word);
  if (status != DecodeStatus::kOk) return status;
  const uint64_t mode = internal::GetUnsigned(word, 12, 4);
  if (mode > static_cast<uint8_t>(PlantMode::kStopped)) return DecodeStatus::kOutOfRange;
  msg.counter = static_cast<uint8_t>(internal::GetUnsigned(word, 8, 4));
  msg.mode = static_cast<PlantMode>(mode);
  msg.step = static_cast<uint32_t>(internal::GetUnsigned(word, 16, 32));
  msg.flags = static_cast<uint8_t>(internal::GetUnsigned(word, 48, 8));
  msg.protocol_version = static_cast<uint8_t>(internal::GetUnsigned(word, 56, 8));
  return DecodeStatus::kOk;
}

// ---------------------------------------------------------------------------
// FirmwareStatus (firmware -> all), id 0x11, DLC 8
//   0..7 CRC | 8..11 counter | 12..15 task state | 16..31 rejected frames uint16
//   32..47 overruns uint16 | 48..55 flags (kFwFlag*) | 56..63 protocol version
// The counts saturate at 65535 (the sender clamps).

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

[[nodiscard]] inline EncodeStatus Encode(const FirmwareStatusMsg& msg, uint8_t node_id,
                                         CanFrame& frame) {
  if (!internal::Begin(MessageId::kFirmwareStatus, node_id, 8, frame)) {
    return EncodeStatus::kBadNode;
  }
  uint64_t word = 0;
  internal::Put(word, 12, 4, static_cast<uint8_t>(msg.task_state));
  internal::Put(word, 16, 16, msg.rejected_frames);
  internal::Put(word, 32, 16, msg.overruns);
  internal::Put(word, 48, 8, msg.flags);
  internal::Put(word, 56, 8, kProtocolVersion);
  internal::Finish(word, kFirmwareStatusDataId, msg.counter, frame);
  return EncodeStatus::kOk;
}

[[nodiscard]] inline DecodeStatus Decode(const CanFrame& frame, FirmwareStatusMsg& msg) {
  uint64_t word = 0;
  const DecodeStatus status =
      internal::Open(frame, MessageId::kFirmwareStatus, 8, kFirmwareStatusDataId, word);
  if (status != DecodeStatus::kOk) return status;
  const uint64_t state = internal::GetUnsigned(word, 12, 4);
  if (state > static_cast<uint8_t>(TaskState::kSafe)) return DecodeStatus::kOutOfRange;
  msg.counter = static_cast<uint8_t>(internal::GetUnsigned(word, 8, 4));
  msg.task_state = static_cast<TaskState>(state);
  msg.rejected_frames = static_cast<uint16_t>(internal::GetUnsigned(word, 16, 16));
  msg.overruns = static_cast<uint16_t>(internal::GetUnsigned(word, 32, 16));
  msg.flags = static_cast<uint8_t>(internal::GetUnsigned(word, 48, 8));
  msg.protocol_version = static_cast<uint8_t>(internal::GetUnsigned(word, 56, 8));
  return DecodeStatus::kOk;
}

/// Decodes a frame of message type Msg and runs the stream's counter check:
/// the one call a receiver needs. msg is written only for new data
/// (IsNewData(result)).
template <typename Msg>
[[nodiscard]] E2eResult Receive(const CanFrame& frame, E2eChecker& checker, Msg& msg) {
  Msg decoded{};
  const DecodeStatus status = Decode(frame, decoded);
  const E2eResult result = checker.Check(status, E2eCounterOf(frame));
  if (IsNewData(result)) msg = decoded;
  return result;
}

}  // namespace hil::protocol
