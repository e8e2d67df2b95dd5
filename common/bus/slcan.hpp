// Copyright the hil_bench authors.
//
// The Lawicel / SLCAN ASCII line protocol (CAN over a serial line), as USB-CAN
// adapters, the kernel's slcan driver (slcand) and can-utils' slcanpty speak
// it. Pure functions, no state, no heap: one frame or command per line, each
// line ended by '\r'.
//
//   tIIIL<2L hex>\r    classic data frame, 11-bit id IIII (3 hex), L = dlc 0..8
//   TIIIIIIIIL...\r    29-bit id           rIIIL\r / RIIIIIIIIL\r  remote frames
//   Sn\r               bitrate n = 0..8 (10k 20k 50k 100k 125k 250k 500k 800k 1M)
//   sXXYY\r            bxCAN-style BTR0/BTR1     O\r open  L\r listen only  C\r close
//   V\r v\r N\r F\r    versions, serial number, status flags    Zn\r time stamps
//   \r                 ack (command accepted)    \a (0x07) nack (refused)
//   z\r Z\r            ack of a transmitted frame (some adapters, auto-poll)
// A frame line may carry a 4-hex-digit time stamp after its data (Z1); it is
// accepted and ignored. Hex digits in either case are accepted; this side
// writes upper case.
#pragma once

#include <cstddef>
#include <cstdint>

#include "common/protocol/can_frame.hpp"

namespace hil::bus::slcan {

/// Longest line this side accepts, without its '\r': T + 8 id + L + 16 data
/// + 4 time stamp = 30.
inline constexpr std::size_t kMaxLineLength = 30;
/// Longest line EncodeFrame writes, with its '\r': t + 3 + 1 + 16 + \r.
inline constexpr std::size_t kMaxFrameLineLength = 22;
inline constexpr char kEndOfLine = '\r';
inline constexpr char kNack = '\a';

/// What one received line is.
enum class LineKind : std::uint8_t {
  kAck = 0,            ///< empty line: the peer accepted a command
  kDataFrame = 1,      ///< t: a classic 11-bit data frame, in ParsedLine::frame
  kExtendedFrame = 2,  ///< T: well-formed, 29-bit id (not ours: ignored, counted)
  kRemoteFrame = 3,    ///< r / R: well-formed remote request (ignored, counted)
  kTransmitAck = 4,    ///< z / Z: the peer sent our frame
  kOpen = 5,           ///< O
  kListenOnly = 6,     ///< L
  kClose = 7,          ///< C
  kBitrate = 8,        ///< Sn, n in ParsedLine::argument (0..8)
  kBitTiming = 9,      ///< sXXYY, BTR0 << 8 | BTR1 in ParsedLine::argument
  kVersion = 10,       ///< V
  kVersionDetail = 11, ///< v
  kSerialNumber = 12,  ///< N
  kStatusFlags = 13,   ///< F
  kTimestamps = 14,    ///< Zn, n in ParsedLine::argument (0 or 1)
  kReply = 15,         ///< another adapter's reply to V/v/N/F (e.g. V1013): no action
  kMalformed = 16,     ///< anything else: counted and dropped, never applied
};

struct ParsedLine {
  LineKind kind = LineKind::kMalformed;
  std::uint32_t argument = 0;
  protocol::CanFrame frame{};
};

/// Value of one hex digit, or -1.
constexpr int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

/// `count` hex digits at `text` into `value`; false if any is not hex.
constexpr bool ParseHex(const char* text, std::size_t count, std::uint32_t& value) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const int digit = HexValue(text[i]);
    if (digit < 0) return false;
    v = (v << 4) | static_cast<std::uint32_t>(digit);
  }
  value = v;
  return true;
}

namespace detail {

// A frame line of `id_digits` id digits: length, id range and dlc checked,
// data decoded when `has_data`.
constexpr bool ParseFrameBody(const char* line, std::size_t length, std::size_t id_digits,
                              std::uint32_t max_id, bool has_data, protocol::CanFrame& frame) {
  if (length < 2 + id_digits) return false;
  std::uint32_t id = 0;
  if (!ParseHex(line + 1, id_digits, id) || id > max_id) return false;
  const int dlc = HexValue(line[1 + id_digits]);
  if (dlc < 0 || dlc > protocol::kMaxDlc) return false;
  const std::size_t data_digits = has_data ? 2 * static_cast<std::size_t>(dlc) : 0;
  const std::size_t bare = 2 + id_digits + data_digits;
  if (length != bare && length != bare + 4) return false;  // + 4: Z1 time stamp
  std::uint32_t ignored_timestamp = 0;
  if (length == bare + 4 && !ParseHex(line + bare, 4, ignored_timestamp)) return false;
  frame.id = id;
  frame.dlc = static_cast<std::uint8_t>(dlc);
  frame.data = {};
  for (std::size_t i = 0; i < data_digits / 2; ++i) {
    std::uint32_t byte = 0;
    if (!ParseHex(line + 2 + id_digits + 2 * i, 2, byte)) return false;
    frame.data[i] = static_cast<std::uint8_t>(byte);
  }
  return true;
}

constexpr bool AllHex(const char* text, std::size_t count) {
  std::uint32_t ignored = 0;
  return count <= 8 && ParseHex(text, count, ignored);
}

}  // namespace detail

/// Classifies one line (without its '\r'). A frame is returned only when every
/// digit, the dlc and the length agree; anything doubtful is kMalformed.
constexpr ParsedLine ParseLine(const char* line, std::size_t length) {
  ParsedLine out;
  if (length == 0) {
    out.kind = LineKind::kAck;
    return out;
  }
  if (length > kMaxLineLength) return out;
  const char command = line[0];
  switch (command) {
    case 't':
      if (detail::ParseFrameBody(line, length, 3, protocol::kMaxStandardId, true, out.frame)) {
        out.kind = LineKind::kDataFrame;
      }
      return out;
    case 'T':
      if (detail::ParseFrameBody(line, length, 8, 0x1FFFFFFFU, true, out.frame)) {
        out.kind = LineKind::kExtendedFrame;
      }
      return out;
    case 'r':
    case 'R': {
      const bool extended = command == 'R';
      if (detail::ParseFrameBody(line, length, extended ? 8 : 3,
                                 extended ? 0x1FFFFFFFU : protocol::kMaxStandardId, false,
                                 out.frame)) {
        out.kind = LineKind::kRemoteFrame;
      }
      return out;
    }
    case 'z':
      if (length == 1) out.kind = LineKind::kTransmitAck;
      return out;
    case 'Z':
      if (length == 1) {
        out.kind = LineKind::kTransmitAck;
      } else if (length == 2 && (line[1] == '0' || line[1] == '1')) {
        out.kind = LineKind::kTimestamps;
        out.argument = static_cast<std::uint32_t>(line[1] - '0');
      }
      return out;
    case 'O':
    case 'L':
    case 'C':
      if (length == 1) {
        out.kind = command == 'O' ? LineKind::kOpen
                                  : (command == 'L' ? LineKind::kListenOnly : LineKind::kClose);
      }
      return out;
    case 'S':
      if (length == 2 && line[1] >= '0' && line[1] <= '8') {
        out.kind = LineKind::kBitrate;
        out.argument = static_cast<std::uint32_t>(line[1] - '0');
      }
      return out;
    case 's':
      if (length == 5 && ParseHex(line + 1, 4, out.argument)) out.kind = LineKind::kBitTiming;
      return out;
    case 'V':
    case 'v':
    case 'N':
    case 'F':
      if (length == 1) {
        out.kind = command == 'V'   ? LineKind::kVersion
                   : command == 'v' ? LineKind::kVersionDetail
                   : command == 'N' ? LineKind::kSerialNumber
                                    : LineKind::kStatusFlags;
      } else if (detail::AllHex(line + 1, length - 1) ||
                 (command == 'N' && length == 5)) {
        out.kind = LineKind::kReply;  // another adapter answering: V1013, F00, NA123
      }
      return out;
    default:
      return out;
  }
}

/// Writes `frame` as "tIIIL<data>\r" into `out` (at least kMaxFrameLineLength
/// bytes); returns the length, or 0 if the frame is not a valid classic frame.
constexpr std::size_t EncodeFrame(const protocol::CanFrame& frame, char* out) {
  constexpr char kDigits[] = "0123456789ABCDEF";
  if (frame.id > protocol::kMaxStandardId || frame.dlc > protocol::kMaxDlc) return 0;
  std::size_t n = 0;
  out[n++] = 't';
  out[n++] = kDigits[(frame.id >> 8) & 0xF];
  out[n++] = kDigits[(frame.id >> 4) & 0xF];
  out[n++] = kDigits[frame.id & 0xF];
  out[n++] = kDigits[frame.dlc];
  for (std::size_t i = 0; i < frame.dlc; ++i) {
    out[n++] = kDigits[frame.data[i] >> 4];
    out[n++] = kDigits[frame.data[i] & 0xF];
  }
  out[n++] = kEndOfLine;
  return n;
}

/// Bitrate of "Sn" [bit/s]; 0 for n > 8.
constexpr std::uint32_t BitrateOfCode(std::uint32_t code) {
  constexpr std::uint32_t kRates[] = {10'000,  20'000,  50'000,  100'000, 125'000,
                                      250'000, 500'000, 800'000, 1'000'000};
  return code <= 8 ? kRates[code] : 0;
}

}  // namespace hil::bus::slcan
