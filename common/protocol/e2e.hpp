// Copyright the hil_bench authors.
//
// End-to-end protection of the bench's frames, in the manner of AUTOSAR E2E
// profile 1 (AUTOSAR_PRS_E2EProtocol, "Profile 1", data id mode BOTH):
//
//   byte 0        CRC-8 SAE J1850 over [data_id & 0xFF, data_id >> 8, bytes 1..dlc-1]
//   bits 8..11    4-bit rolling counter, +1 (mod 16) per new frame of that message
//
// The 16-bit data id is implicit: both ends know it per message (messages.hpp),
// it is never sent. A frame that lands under the wrong message definition, or
// a frame from an older protocol, fails the CRC.
//
// The receiver side is split in two: the message decoder (messages.hpp) checks
// id, length, CRC and value ranges and returns a DecodeStatus; E2eChecker adds
// the counter check for one stream of frames and keeps counts per result.
// Only kOk and kOkSomeLost frames may be applied; every other result is counted
// and the frame dropped.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>

#include "common/protocol/can_frame.hpp"
#include "common/protocol/crc8.hpp"

namespace hil::protocol {

/// Counter field: bits 8..11 of every frame (low nibble of byte 1), 4 bits:
/// every sender and checker counts with these.
inline constexpr uint8_t kCounterModulus = 16;
/// The counter value a sequence number maps to (n mod 16).
constexpr uint8_t CounterOf(uint64_t sequence) {
  return static_cast<uint8_t>(sequence % kCounterModulus);
}
/// The counter after c.
constexpr uint8_t NextCounter(uint8_t c) { return CounterOf(uint64_t{c} + 1U); }
/// How far b is ahead of a, mod 16 (0 = same counter).
constexpr uint8_t CounterDelta(uint8_t a, uint8_t b) {
  return CounterOf(static_cast<uint8_t>(b - a));
}

/// What a message decoder found, before any counter check.
enum class DecodeStatus : uint8_t {
  kOk = 0,
  kBadLength = 1,   ///< DLC is not the message's DLC
  kBadCrc = 2,      ///< byte 0 is not the CRC over data id + payload
  kUnknownId = 3,   ///< the frame's id is not this message (or not an 11-bit id)
  kOutOfRange = 4,  ///< CRC good, but a field holds a value the protocol forbids
};

/// The result of receiving one frame of a protected stream.
enum class E2eResult : uint8_t {
  kOk = 0,             ///< new frame, counter = last + 1 (or the first frame after Reset)
  kOkSomeLost = 1,     ///< new frame, 1..max_delta_counter-1 frames were lost in between
  kRepeated = 2,       ///< same counter as the last accepted frame: not new, not applied
  kWrongSequence = 3,  ///< counter jumped by more than max_delta_counter: rejected
  kBadCrc = 4,         ///< rejected
  kBadLength = 5,      ///< rejected
  kUnknownId = 6,      ///< rejected
  kOutOfRange = 7,     ///< rejected
  kNoNewData = 8,      ///< a receive cycle (period) ended with no new frame of the stream
};

inline constexpr std::size_t kE2eResultCount = 9;

/// Default largest accepted counter step: 2, i.e. one lost frame between two
/// accepted ones is tolerated; a longer gap is kWrongSequence.
inline constexpr uint8_t kDefaultMaxCounterGap = 2;

/// Whether a frame with this result carries new data that may be applied.
constexpr bool IsNewData(E2eResult result) {
  return result == E2eResult::kOk || result == E2eResult::kOkSomeLost;
}

/// Whether this result counts as a rejected frame (bad frame on the bus). A
/// repeated frame is not rejected: lockstep re-sends are repeats by design;
/// kNoNewData is no frame at all.
constexpr bool IsRejected(E2eResult result) {
  return !IsNewData(result) && result != E2eResult::kRepeated &&
         result != E2eResult::kNoNewData;
}

constexpr E2eResult ToE2eResult(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::kOk:
      return E2eResult::kOk;
    case DecodeStatus::kBadLength:
      return E2eResult::kBadLength;
    case DecodeStatus::kBadCrc:
      return E2eResult::kBadCrc;
    case DecodeStatus::kUnknownId:
      return E2eResult::kUnknownId;
    case DecodeStatus::kOutOfRange:
      return E2eResult::kOutOfRange;
  }
  return E2eResult::kUnknownId;
}

constexpr const char* ToString(E2eResult result) {
  switch (result) {
    case E2eResult::kOk:
      return "ok";
    case E2eResult::kOkSomeLost:
      return "ok_some_lost";
    case E2eResult::kRepeated:
      return "repeated";
    case E2eResult::kWrongSequence:
      return "wrong_sequence";
    case E2eResult::kBadCrc:
      return "bad_crc";
    case E2eResult::kBadLength:
      return "bad_length";
    case E2eResult::kUnknownId:
      return "unknown_id";
    case E2eResult::kOutOfRange:
      return "out_of_range";
    case E2eResult::kNoNewData:
      return "no_new_data";
  }
  return "?";
}

constexpr const char* ToString(DecodeStatus status) { return ToString(ToE2eResult(status)); }

/// Counts of frames per result (one stream, or a whole bus).
struct E2eCounters {
  std::array<uint32_t, kE2eResultCount> by_result = {};
  uint32_t lost_frames = 0;  ///< frames skipped over, summed over kOkSomeLost results

  constexpr void Add(E2eResult result) {
    uint32_t& n = by_result[static_cast<std::size_t>(result)];
    if (n != UINT32_MAX) ++n;
  }
  constexpr uint32_t Of(E2eResult result) const {
    return by_result[static_cast<std::size_t>(result)];
  }
  /// Frames that were dropped as bad (wrong sequence, CRC, length, id, range).
  constexpr uint32_t Rejected() const {
    uint32_t sum = 0;
    for (std::size_t i = 0; i < kE2eResultCount; ++i) {
      if (IsRejected(static_cast<E2eResult>(i))) sum += by_result[i];
    }
    return sum;
  }
};

/// CRC of a frame's payload under a data id: over [id low, id high, bytes 1..dlc-1].
/// The same CRC over a payload held as a little-endian word (byte i =
/// bits 8i..8i+7) with `dlc` bytes: no byte is stored or loaded one by one.
/// Every frame the loop sends and checks has 8 bytes: that case is
/// straight-line code (the register after the data id folds at compile time
/// where the data id is a constant).
constexpr uint8_t E2eCrcOfWord(uint16_t data_id, uint64_t word, uint8_t dlc) {
  const auto& s = internal::kCrc8Slices;
  const uint8_t id_bytes[2] = {static_cast<uint8_t>(data_id & 0xFFU),
                               static_cast<uint8_t>(data_id >> 8)};
  const uint8_t reg = Crc8FoldN<2>(kCrc8Init, id_bytes);
  const auto byte = [word](std::size_t i) { return static_cast<uint8_t>(word >> (8U * i)); };
  if (dlc >= kMaxDlc) {
    return Crc8Finish(static_cast<uint8_t>(s[6][reg] ^ s[6][byte(1)] ^ s[5][byte(2)] ^
                                           s[4][byte(3)] ^ s[3][byte(4)] ^ s[2][byte(5)] ^
                                           s[1][byte(6)] ^ s[0][byte(7)]));
  }
  if (dlc <= 1) return Crc8Finish(reg);
  const std::size_t n = dlc - 1U;  // bytes 1..n
  unsigned f = s[n - 1][reg];
  for (std::size_t i = 1; i <= n; ++i) f ^= s[n - i][byte(i)];
  return Crc8Finish(static_cast<uint8_t>(f));
}

// On little-endian targets (x86, Cortex-M) a payload word is one 8-byte
// copy; in constant evaluation, and elsewhere, the portable byte loop.
#if defined(__GNUC__) && defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define HIL_PAYLOAD_WORD_COPY 1
#else
#define HIL_PAYLOAD_WORD_COPY 0
#endif

/// The payload of a frame as a little-endian word (byte i = bits 8i..8i+7).
constexpr uint64_t PayloadWord(const CanFrame& frame) {
#if HIL_PAYLOAD_WORD_COPY
  if (!__builtin_is_constant_evaluated()) {
    uint64_t w = 0;
    __builtin_memcpy(&w, frame.data.data(), sizeof w);
    return w;
  }
#endif
  uint64_t word = 0;
  for (int i = 7; i >= 0; --i) word = (word << 8) | frame.data[static_cast<std::size_t>(i)];
  return word;
}

/// The same CRC over a frame held in memory: an 8-byte frame's bytes are
/// read one by one, as the tables want them (no word to shift apart).
constexpr uint8_t E2eCrc(uint16_t data_id, const CanFrame& frame) {
  if (frame.dlc < kMaxDlc) return E2eCrcOfWord(data_id, PayloadWord(frame), frame.dlc);
  const auto& s = internal::kCrc8Slices;
  const uint8_t id_bytes[2] = {static_cast<uint8_t>(data_id & 0xFFU),
                               static_cast<uint8_t>(data_id >> 8)};
  const uint8_t reg = Crc8FoldN<2>(kCrc8Init, id_bytes);
  const auto& d = frame.data;
  return Crc8Finish(static_cast<uint8_t>(s[6][reg] ^ s[6][d[1]] ^ s[5][d[2]] ^ s[4][d[3]] ^
                                         s[3][d[4]] ^ s[2][d[5]] ^ s[1][d[6]] ^ s[0][d[7]]));
}

/// Stores a payload word into the frame's 8 data bytes (little-endian).
constexpr void StorePayloadWord(uint64_t word, CanFrame& frame) {
#if HIL_PAYLOAD_WORD_COPY
  if (!__builtin_is_constant_evaluated()) {
    __builtin_memcpy(frame.data.data(), &word, sizeof word);
    return;
  }
#endif
  for (std::size_t i = 0; i < 8; ++i) {
    frame.data[i] = static_cast<uint8_t>(word & 0xFFU);
    word >>= 8;
  }
}

/// E2E protection of a payload still in a register: sets the counter (bits
/// 8..11) and the CRC (byte 0) over the first dlc bytes and returns the
/// word, so that the frame is then stored once, whole.
constexpr uint64_t E2eProtectWord(uint16_t data_id, uint8_t counter, uint64_t word, uint8_t dlc) {
  word = (word & ~uint64_t{0x0FFFU}) | (uint64_t{CounterOf(counter)} << 8U);
  return word | E2eCrcOfWord(data_id, word, dlc);
}

/// Writes the counter (mod 16) into bits 8..11 and then the CRC into byte 0.
/// Call it last, after every other field of the frame is in place.
constexpr void E2eProtect(uint16_t data_id, uint8_t counter, CanFrame& frame) {
  frame.data[1] = static_cast<uint8_t>((frame.data[1] & 0xF0U) | CounterOf(counter));
  frame.data[0] = E2eCrc(data_id, frame);
}

constexpr uint8_t E2eCounterOf(const CanFrame& frame) { return CounterOf(frame.data[1]); }

constexpr bool E2eCrcMatches(uint16_t data_id, const CanFrame& frame) {
  return frame.dlc >= 2 && frame.data[0] == E2eCrc(data_id, frame);
}

/// Receiver-side counter check for one stream of frames (one message id from
/// one sender), with counts per result.
///
/// Counter rule (profile 1): delta = (counter - last_accepted) mod 16.
///   delta 0, same CRC byte         -> kRepeated (the same frame again)
///   delta 0, another CRC byte      -> kWrongSequence (a second, different frame
///                                     under a counter already used: a conflict,
///                                     never applied)
///   delta 1                        -> kOk
///   1 < delta <= max_delta_counter -> kOkSomeLost (delta - 1 frames lost)
///   delta > max_delta_counter      -> kWrongSequence; the frame is dropped. The
///                                     reference moves only if the next frame
///                                     continues from it (a sender that restarted
///                                     costs one frame; a stray frame, none).
/// The first frame after construction or Reset() is accepted as kOk.
/// NoNewData() ends a receive cycle (a period) in which no new frame came: it
/// counts kNoNewData (the receiver's "no fresh data" state, AUTOSAR's
/// E2E_P01STATUS_NONEWDATA).
class E2eChecker {
 public:
  struct Config {
    /// Largest accepted counter step; 1 accepts no loss at all. 1..15.
    uint8_t max_delta_counter = kDefaultMaxCounterGap;
  };

  constexpr E2eChecker() = default;
  explicit constexpr E2eChecker(Config config) : config_(config) {
    if (config_.max_delta_counter < 1) config_.max_delta_counter = 1;
    if (config_.max_delta_counter > kCounterModulus - 1) {
      config_.max_delta_counter = kCounterModulus - 1;
    }
  }

  /// Classifies one received frame from its decode status and its counter,
  /// counts the result and, for new data, remembers the counter.
  /// `digest` is the frame's CRC byte (byte 0): it tells a true repeat from a
  /// different frame that reuses the last counter.
  [[nodiscard]] constexpr E2eResult Check(DecodeStatus status, uint8_t counter,
                                          uint8_t digest) {
    E2eResult result = ToE2eResult(status);
    if (status == DecodeStatus::kOk) {
      result = CheckCounter(CounterOf(counter), digest);
    }
    counters_.Add(result);
    return result;
  }
  /// Without the content check (every same-counter frame is a repeat).
  [[nodiscard]] constexpr E2eResult Check(DecodeStatus status, uint8_t counter) {
    return Check(status, counter, last_digest_);
  }
  /// As above, for a frame (its counter and CRC byte).
  [[nodiscard]] constexpr E2eResult Check(DecodeStatus status, const CanFrame& frame) {
    return Check(status, E2eCounterOf(frame), frame.data[0]);
  }

  /// A receive cycle ended without new data: counted as kNoNewData.
  constexpr E2eResult NoNewData() {
    counters_.Add(E2eResult::kNoNewData);
    return E2eResult::kNoNewData;
  }

  /// Forgets the last counter (e.g. at a RunControl start): the next good
  /// frame is accepted whatever its counter. Counts are kept.
  constexpr void Reset() {
    have_last_ = false;
    have_candidate_ = false;
  }
  constexpr void ResetCounters() { counters_ = E2eCounters{}; }

  constexpr const E2eCounters& counters() const { return counters_; }
  constexpr bool has_last_counter() const { return have_last_; }
  constexpr uint8_t last_counter() const { return last_counter_; }

 private:
  constexpr E2eResult CheckCounter(uint8_t counter, uint8_t digest) {
    if (!have_last_) {
      have_last_ = true;
      last_counter_ = counter;
      last_digest_ = digest;
      return E2eResult::kOk;
    }
    const uint8_t delta = CounterDelta(last_counter_, counter);
    if (delta == 0) {
      return digest == last_digest_ ? E2eResult::kRepeated : E2eResult::kWrongSequence;
    }
    if (delta <= config_.max_delta_counter) {
      // In sequence with the reference (a stray frame in between is ignored).
      last_counter_ = counter;
      last_digest_ = digest;
      have_candidate_ = false;
      if (delta == 1) return E2eResult::kOk;
      counters_.lost_frames += static_cast<uint32_t>(delta - 1U);
      return E2eResult::kOkSomeLost;
    }
    // Out of sequence. Resynchronise only when the next frame continues the
    // new count (a sender that restarted, or a long gap): a single stray frame
    // with a valid CRC cannot move the reference of the real stream.
    if (have_candidate_ && counter == NextCounter(candidate_)) {
      last_counter_ = counter;
      last_digest_ = digest;
      have_candidate_ = false;
      return E2eResult::kOk;
    }
    candidate_ = counter;
    have_candidate_ = true;
    return E2eResult::kWrongSequence;
  }

  Config config_{};
  E2eCounters counters_{};
  uint8_t last_counter_ = 0;
  uint8_t last_digest_ = 0;  // CRC byte of the last accepted frame
  bool have_last_ = false;
  uint8_t candidate_ = 0;        // counter of the last out-of-sequence frame
  bool have_candidate_ = false;
};

}  // namespace hil::protocol
