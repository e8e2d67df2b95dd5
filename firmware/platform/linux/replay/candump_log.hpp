// A recorded bus log in candump's -L format ("(SEC.USEC) IFACE ID#DATA", one
// frame a line: what tools/run-hil writes as candump.log), read into frames
// with their line and time stamp. Lines that are not frames (bad syntax, a
// cut last line) are errors naming file and line. Extended ids, remote frames
// and CAN FD frames are valid lines but never reach the control task (the
// transports drop them): they are counted and left out. HOST-ONLY.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/error/error.hpp"
#include "common/protocol/can_frame.hpp"

namespace hil::replay {

struct LoggedFrame {
  std::size_t line = 0;  // 1-based line of the log
  int64_t time_ns = 0;   // candump's time stamp [ns since the epoch]
  protocol::CanFrame frame{};
};

struct CandumpLog {
  std::string file;
  std::vector<LoggedFrame> frames;  // classic 11-bit data frames, in log order
  uint64_t extended = 0;            // 29-bit ids (left out)
  uint64_t remote = 0;              // remote frames (left out)
  uint64_t fd = 0;                  // CAN FD frames (left out)
  uint64_t blank_lines = 0;
};

/// Parses the log's text; `file` names it in errors ("FILE:LINE: reason").
[[nodiscard]] host::Result<CandumpLog> ParseCandump(const std::string& text,
                                                    const std::string& file);
/// Reads and parses the file at `path`.
[[nodiscard]] host::Result<CandumpLog> ReadCandump(const std::string& path);

/// "ID#DATA" of a frame (candump's spelling: 3 hex digits, bytes in hex).
[[nodiscard]] std::string FrameText(const protocol::CanFrame& frame);

}  // namespace hil::replay
