// Copyright the hil_bench authors.
//
// The codec of the bench's CAN messages (message_catalogue.hpp): Encode,
// Decode, Quantize and Receive for every message struct. Encoding rounds to
// nearest (ties away from zero) and saturates at the field's limits,
// reporting it; decoding divides the integer raw value by the exact power of
// ten 1/LSB, one correctly rounded IEEE operation, so every platform decodes
// to the same bits.
//
// The bit positions live only in the catalogue's field tables. Encode,
// Decode and Quantize of every message are the same three generic routines
// (internal::EncodeMessage, DecodeMessage, QuantizeMessage) walking a table
// together with the message's members (internal::Layout<Msg>::Members).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <tuple>
#include <type_traits>
#include <utility>

#include "common/math/round_half_away.hpp"
#include "common/protocol/can_frame.hpp"
#include "common/protocol/e2e.hpp"
#include "common/protocol/message_catalogue.hpp"
#include "common/protocol/protocol_version.hpp"

namespace hil::protocol {

/// What an encoder did with the values it was given.
enum class EncodeStatus : uint8_t {
  kOk = 0,
  kSaturated = 1,  ///< a value was outside its field and was clamped to the limit
  kNotFinite = 2,  ///< a value was NaN/inf; sent as the field's "not available" value where
                   ///< it has one (Position, Velocity), else 0 (or the low limit)
  kBadNode = 3,    ///< node id > 15: nothing was written
};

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
  const double scaled = math::RoundHalfAway(physical * scale);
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
// The public codec, for every message struct of the catalogue (StateMsg ...
// FirmwareStatusMsg).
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
