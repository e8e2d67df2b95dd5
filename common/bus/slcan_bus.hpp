// Copyright the hil_bench authors.
//
// bus::CanBus over a serial line speaking SLCAN (common/bus/slcan.hpp): the
// firmware's transport where the MCU has a UART but no CAN controller to use
// (QEMU's STM32F405 model), or where a USB-CAN adapter speaks ASCII.
//
// Two roles, one parser:
//  - kApplication: this side is the host program of an adapter (the firmware
//    under QEMU facing can-utils' slcanpty). It sends "Sn\r" then "O\r", each
//    repeated every open_retry_ns until acknowledged (QEMU drops serial output
//    until someone opens the pty, and slcanpty forwards nothing before "O").
//    Acks carry no name: when a repeated "Sn" was in flight (not lost), its
//    second ack is taken for O's, and IsOpen() runs one line ahead of the
//    adapter; what the adapter receives from CAN in between is dropped, which
//    the protocol above absorbs (the plant re-sends until answered).
//  - kAdapter: this side is the adapter (facing the kernel's slcan driver,
//    slcand). It answers every command with '\r' or '\a', forwards frames only
//    while open, and replies "z\r" to every frame it takes off the line.
// Every line is validated whole before anything is applied: a malformed line
// (bad hex, a dlc the digits do not match, an id out of range, an overlong
// line, an unknown command) is counted and dropped; an adapter nacks it.
//
// No heap, no blocking: received frames wait in a fixed ring, bytes to send in
// a fixed byte ring (a frame is queued whole or refused). Single-threaded:
// call the bus (Receive/Send/WaitReadable/Service) from one context only.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "common/bus/can_bus.hpp"
#include "common/bus/memory_bus.hpp"
#include "common/bus/serial_port.hpp"
#include "common/bus/slcan.hpp"

namespace hil::bus {

enum class SlcanRole : std::uint8_t {
  kApplication = 0,  ///< opens the channel of an adapter (faces slcanpty)
  kAdapter = 1,      ///< is the adapter (faces slcand / an SLCAN application)
};

struct SlcanConfig {
  SlcanRole role = SlcanRole::kApplication;
  std::uint8_t bitrate_code = 8;             ///< kApplication: "Sn" sent on open (8 = 1 Mbit/s)
  std::uint64_t open_retry_ns = 50'000'000;  ///< kApplication: resend period while unacked [ns]
};

/// What the serial side saw; all monotonic.
struct SlcanStats {
  std::uint64_t lines_rx = 0;          ///< lines ended by '\r' (acks included)
  std::uint64_t frames_rx = 0;         ///< well-formed 't' lines taken off the line
  std::uint64_t malformed_lines = 0;   ///< dropped, never applied (overlong ones included)
  std::uint64_t overlong_lines = 0;    ///< longer than slcan::kMaxLineLength
  std::uint64_t frames_closed = 0;     ///< kAdapter: frames refused because the channel is closed
  std::uint64_t acks_rx = 0;           ///< '\r' alone
  std::uint64_t nacks_rx = 0;          ///< '\a'
  std::uint64_t transmit_acks_rx = 0;  ///< "z" / "Z"
  std::uint64_t commands_acked = 0;    ///< kAdapter: commands answered '\r' (or with a reply)
  std::uint64_t commands_nacked = 0;   ///< kAdapter: commands answered '\a'
  std::uint64_t open_attempts = 0;     ///< kApplication: "Sn"/"O" lines sent
  std::uint64_t replies_dropped = 0;   ///< kAdapter: an answer found the transmit ring full
};

template <std::size_t kRxFrames = 16, std::size_t kTxBytes = 256>
class SlcanBus final : public CanBus {
  static_assert(kTxBytes >= 2 * slcan::kMaxFrameLineLength, "room for two frame lines");

 public:
  SlcanBus(SerialPort& port, const SlcanConfig& config) : port_(port), config_(config) {}

  /// Pumps received bytes, flushes queued ones and (kApplication) starts or
  /// repeats the open sequence when open_retry_ns has passed since the last
  /// line of it. Call it every period; Receive/Send/WaitReadable also pump.
  void Service(std::uint64_t now_ns) {
    if (config_.role == SlcanRole::kApplication && open_step_ != OpenStep::kOpen) {
      if (!attempt_sent_ || now_ns - last_attempt_ns_ >= config_.open_retry_ns) {
        SendOpenStep();
        last_attempt_ns_ = now_ns;
        attempt_sent_ = true;
      }
    }
    Pump();
    Flush();
  }

  /// kApplication: the adapter acknowledged "O". kAdapter: a peer opened us.
  bool IsOpen() const { return open_step_ == OpenStep::kOpen; }

  /// Every queued byte has been handed to the port (nothing left to flush).
  bool TxIdle() const { return tx_used_ == 0; }

  /// kAdapter: the bitrate code of the last accepted "Sn" (8 if none).
  std::uint8_t bitrate_code() const { return bitrate_code_; }

  const SlcanStats& slcan_stats() const { return slcan_; }

  /// Stamps received frames from this clock (default: 0, none).
  void SetTimestampSource(TimestampFn now_ns, void* context) {
    now_ns_ = now_ns;
    now_context_ = context;
  }

 private:
  enum class OpenStep : std::uint8_t { kBitrate, kOpenCommand, kOpen };

  bool DoReceive(protocol::CanFrame& frame) override {
    Pump();
    Flush();
    if (!frames_.Pop(frame)) return false;
    ++stats_.rx;
    return true;
  }

  bool DoSend(const protocol::CanFrame& frame) override {
    if (!IsValidClassicFrame(frame)) {
      ++stats_.tx_errors;
      return false;
    }
    if (config_.role == SlcanRole::kAdapter && !IsOpen()) {
      ++stats_.tx_errors;  // a closed adapter forwards nothing (Lawicel)
      return false;
    }
    char line[slcan::kMaxFrameLineLength];
    const std::size_t length = slcan::EncodeFrame(frame, line);
    if (!Queue(line, length)) {
      ++stats_.tx_dropped_enobufs;
      Flush();
      return false;
    }
    ++stats_.tx;
    Flush();
    return true;
  }

  // Waits for the port, then parses; repeats (bounded) while bytes arrive
  // that do not complete a frame, so an ack or half a line is not a timeout.
  bool DoWaitReadable(std::int64_t timeout_ns) override {
    Flush();
    Pump();
    for (std::size_t i = 0; frames_.Empty() && i <= slcan::kMaxLineLength + 1; ++i) {
      if (!port_.WaitReadable(timeout_ns)) break;
      Pump();
      Flush();  // an adapter's answers
    }
    return !frames_.Empty();
  }

  BusStats DoStats() const override { return stats_; }

  // Reads what the port has, bounded per call so one call stays short.
  void Pump() {
    std::uint8_t chunk[32];
    for (std::size_t budget = 0; budget < kMaxBytesPerPump; budget += sizeof(chunk)) {
      const std::size_t n = port_.Read(chunk, sizeof(chunk));
      for (std::size_t i = 0; i < n; ++i) Consume(static_cast<char>(chunk[i]));
      if (n < sizeof(chunk)) return;
    }
  }

  void Consume(char c) {
    if (c == slcan::kEndOfLine) {
      EndLine();
    } else if (c == slcan::kNack && line_length_ == 0 && !overlong_) {
      ++slcan_.nacks_rx;
      if (config_.role == SlcanRole::kApplication && open_step_ != OpenStep::kOpen) {
        open_step_ = OpenStep::kBitrate;  // start over at the next retry
      }
    } else if (c == '\n' && line_length_ == 0 && !overlong_) {
      // "\r\n" line ends: the '\n' opens no line
    } else if (line_length_ < slcan::kMaxLineLength) {
      line_[line_length_++] = c;
    } else {
      overlong_ = true;
    }
  }

  void EndLine() {
    ++slcan_.lines_rx;
    if (overlong_) {
      ++slcan_.overlong_lines;
      Malformed();
    } else {
      Apply(slcan::ParseLine(line_.data(), line_length_));
    }
    line_length_ = 0;
    overlong_ = false;
  }

  void Malformed() {
    ++slcan_.malformed_lines;
    ++stats_.rx_error_frames;  // the serial link's error frame
    if (config_.role == SlcanRole::kAdapter) Nack();
  }

  void Apply(const slcan::ParsedLine& line) {
    using slcan::LineKind;
    switch (line.kind) {
      case LineKind::kMalformed:
        Malformed();
        return;
      case LineKind::kAck:
        ++slcan_.acks_rx;
        if (config_.role == SlcanRole::kApplication) OpenStepAcked();
        return;
      case LineKind::kTransmitAck:
        ++slcan_.transmit_acks_rx;
        return;
      case LineKind::kReply:
        return;  // an adapter's answer to V/N/F: nothing to apply
      case LineKind::kDataFrame:
        AcceptFrame(line.frame);
        return;
      case LineKind::kExtendedFrame:
      case LineKind::kRemoteFrame:
        ++stats_.rx_ignored;  // well formed, but not a classic 11-bit data frame
        if (config_.role == SlcanRole::kAdapter) Reply(IsOpen() ? "z\r" : "\a");
        return;
      default:
        AnswerCommand(line);
        return;
    }
  }

  void AcceptFrame(protocol::CanFrame frame) {
    if (config_.role == SlcanRole::kAdapter) {
      if (!IsOpen()) {
        ++slcan_.frames_closed;
        Nack();
        return;
      }
      Reply("z\r");
    }
    ++slcan_.frames_rx;
    frame.rx_timestamp_ns = now_ns_ != nullptr ? now_ns_(now_context_) : 0;
    if (!frames_.Push(frame)) {
      ++stats_.rx_overruns;  // the task fell behind: the newest frame is lost
      overrun_flag_ = true;
    }
  }

  // kAdapter answers; kApplication ignores commands (they are not for it).
  void AnswerCommand(const slcan::ParsedLine& line) {
    using slcan::LineKind;
    if (config_.role != SlcanRole::kAdapter) {
      Malformed();  // an adapter never sends commands
      return;
    }
    const bool open = IsOpen();
    switch (line.kind) {
      case LineKind::kOpen:
      case LineKind::kListenOnly:
        if (open) return Nack();
        open_step_ = OpenStep::kOpen;
        return Ack();
      case LineKind::kClose:
        open_step_ = OpenStep::kBitrate;
        return Ack();  // closing a closed channel is harmless (slcand sends C first)
      case LineKind::kBitrate:
        if (open) return Nack();
        bitrate_code_ = static_cast<std::uint8_t>(line.argument);
        return Ack();
      case LineKind::kBitTiming:
        return open ? Nack() : Ack();
      case LineKind::kTimestamps:
        return line.argument == 0 ? Ack() : Nack();  // this adapter stamps nothing
      case LineKind::kVersion:
        return AckWith("V0100\r");
      case LineKind::kVersionDetail:
        return AckWith("v0100\r");
      case LineKind::kSerialNumber:
        return AckWith("NHIL0\r");
      case LineKind::kStatusFlags: {
        // Bit 3: data overrun since the last F (Lawicel), then cleared.
        const char status[] = {'F', '0', overrun_flag_ ? '8' : '0', '\r', '\0'};
        overrun_flag_ = false;
        return AckWith(status);
      }
      default:
        return Nack();
    }
  }

  void Ack() {
    ++slcan_.commands_acked;
    Reply("\r");
  }
  void AckWith(const char* text) {
    ++slcan_.commands_acked;
    Reply(text);
  }
  void Nack() {
    ++slcan_.commands_nacked;
    Reply("\a");
  }
  void Reply(const char* text) {
    std::size_t length = 0;
    while (text[length] != '\0') ++length;
    if (!Queue(text, length)) ++slcan_.replies_dropped;
  }

  void SendOpenStep() {
    ++slcan_.open_attempts;
    if (open_step_ == OpenStep::kBitrate) {
      const char line[] = {'S', static_cast<char>('0' + (config_.bitrate_code % 9)), '\r'};
      (void)Queue(line, sizeof(line));
    } else {
      (void)Queue("O\r", 2);
    }
  }

  void OpenStepAcked() {
    if (open_step_ == OpenStep::kBitrate && attempt_sent_) {
      open_step_ = OpenStep::kOpenCommand;
      SendOpenStep();
    } else if (open_step_ == OpenStep::kOpenCommand) {
      open_step_ = OpenStep::kOpen;
    }
  }

  // A line goes into the ring whole or not at all.
  bool Queue(const char* bytes, std::size_t count) {
    if (count > kTxBytes - tx_used_) return false;
    for (std::size_t i = 0; i < count; ++i) {
      tx_[(tx_tail_ + tx_used_ + i) % kTxBytes] = static_cast<std::uint8_t>(bytes[i]);
    }
    tx_used_ += count;
    return true;
  }

  void Flush() {
    while (tx_used_ > 0) {
      const std::size_t contiguous =
          tx_tail_ + tx_used_ <= kTxBytes ? tx_used_ : kTxBytes - tx_tail_;
      const std::size_t written = port_.Write(&tx_[tx_tail_], contiguous);
      tx_tail_ = (tx_tail_ + written) % kTxBytes;
      tx_used_ -= written;
      if (written < contiguous) return;  // the port is full: the rest goes next call
    }
  }

  static constexpr std::size_t kMaxBytesPerPump = 512;

  SerialPort& port_;
  SlcanConfig config_;
  FrameRing<kRxFrames> frames_;
  std::array<char, slcan::kMaxLineLength> line_{};
  std::size_t line_length_ = 0;
  bool overlong_ = false;
  std::array<std::uint8_t, kTxBytes> tx_{};
  std::size_t tx_tail_ = 0;
  std::size_t tx_used_ = 0;
  OpenStep open_step_ = OpenStep::kBitrate;
  bool attempt_sent_ = false;
  std::uint64_t last_attempt_ns_ = 0;
  std::uint8_t bitrate_code_ = 8;
  bool overrun_flag_ = false;
  TimestampFn now_ns_ = nullptr;
  void* now_context_ = nullptr;
  BusStats stats_{};
  SlcanStats slcan_{};
};

}  // namespace hil::bus
