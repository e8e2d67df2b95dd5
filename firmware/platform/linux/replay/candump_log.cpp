#include "firmware/platform/linux/replay/candump_log.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace hil::replay {
namespace {

using protocol::CanFrame;

// What one line holds.
enum class LineKind { kFrame, kExtended, kRemote, kFd };

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// "(SEC.USEC)" at the start of `s`; advances `pos` past it. "" or the reason.
std::string ParseTime(const std::string& s, std::size_t& pos, int64_t& time_ns) {
  if (s.empty() || s[0] != '(') return "no time stamp '(SEC.USEC)' at the start";
  const std::size_t close = s.find(')');
  const std::size_t dot = s.find('.');
  if (close == std::string::npos || dot == std::string::npos || dot > close || dot == 1 ||
      close == dot + 1) {
    return "time stamp is not (SEC.USEC)";
  }
  int64_t sec = 0, frac_ns = 0, scale = 100'000'000;
  for (std::size_t i = 1; i < dot; ++i) {
    if (s[i] < '0' || s[i] > '9' || i > 12) return "time stamp is not (SEC.USEC)";
    sec = sec * 10 + (s[i] - '0');
  }
  for (std::size_t i = dot + 1; i < close; ++i) {
    if (s[i] < '0' || s[i] > '9' || i - dot > 9) return "time stamp is not (SEC.USEC)";
    frac_ns += (s[i] - '0') * scale;
    scale /= 10;
  }
  time_ns = sec * 1'000'000'000 + frac_ns;
  pos = close + 1;
  return "";
}

// "ID#DATA" (or ID#R, ID##F...) into `frame`. "" or the reason.
std::string ParseFrame(const std::string& text, CanFrame& frame, LineKind& kind) {
  const std::size_t hash = text.find('#');
  if (hash == std::string::npos || hash == 0) return "no ID#DATA frame";
  uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int d = HexDigit(text[i]);
    if (d < 0) return "CAN id '" + text.substr(0, hash) + "' is not hexadecimal";
    id = id * 16 + static_cast<uint32_t>(d);
  }
  if (hash == 8) {
    kind = LineKind::kExtended;
    return "";
  }
  if (hash > 3 || id > protocol::kMaxStandardId) {
    return "CAN id '" + text.substr(0, hash) + "': neither 3 (standard) nor 8 (extended) digits";
  }
  const std::string data = text.substr(hash + 1);
  if (!data.empty() && data[0] == '#') {
    kind = LineKind::kFd;
    return "";
  }
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    kind = LineKind::kRemote;
    return "";
  }
  if (data.size() % 2 != 0) return "data '" + data + "' has an odd number of hex digits";
  if (data.size() > 2U * protocol::kMaxDlc) return "data '" + data + "' is longer than 8 bytes";
  frame = CanFrame{};
  frame.id = id;
  frame.dlc = static_cast<uint8_t>(data.size() / 2);
  for (uint8_t i = 0; i < frame.dlc; ++i) {
    const int hi = HexDigit(data[2U * i]), lo = HexDigit(data[2U * i + 1]);
    if (hi < 0 || lo < 0) return "data '" + data + "' is not hexadecimal";
    frame.data[i] = static_cast<uint8_t>(hi * 16 + lo);
  }
  kind = LineKind::kFrame;
  return "";
}

// One line: "(SEC.USEC) IFACE FRAME" (anything after the frame is refused).
std::string ParseLine(const std::string& line, LoggedFrame& out, LineKind& kind) {
  std::size_t pos = 0;
  if (std::string e = ParseTime(line, pos, out.time_ns); !e.empty()) return e;
  std::istringstream rest(line.substr(pos));
  std::string iface, frame, extra;
  if (!(rest >> iface >> frame)) return "expected '(SEC.USEC) IFACE ID#DATA'";
  if (rest >> extra) return "unexpected text after the frame: '" + extra + "'";
  return ParseFrame(frame, out.frame, kind);
}

}  // namespace

host::Result<CandumpLog> ParseCandump(const std::string& text, const std::string& file) {
  CandumpLog log;
  log.file = file;
  std::size_t begin = 0, n = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    const bool cut = end == std::string::npos;
    if (cut) end = text.size();
    std::string line = text.substr(begin, end - begin);
    begin = end + 1;
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) {
      ++log.blank_lines;
      continue;
    }
    LoggedFrame f;
    f.line = n;
    LineKind kind = LineKind::kFrame;
    std::string reason = ParseLine(line, f, kind);
    if (!reason.empty()) {
      if (cut) reason += " (the last line has no newline: a cut record?)";
      return host::Result<CandumpLog>::Fail(
          host::Error{file + ":" + std::to_string(n), "", reason});
    }
    switch (kind) {
      case LineKind::kFrame:
        log.frames.push_back(f);
        break;
      case LineKind::kExtended:
        ++log.extended;
        break;
      case LineKind::kRemote:
        ++log.remote;
        break;
      case LineKind::kFd:
        ++log.fd;
        break;
    }
  }
  return host::Result<CandumpLog>::Ok(std::move(log));
}

host::Result<CandumpLog> ReadCandump(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return host::Result<CandumpLog>::Fail(
        host::Error{path, "", std::string("cannot read the bus log: ") + std::strerror(errno)});
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    return host::Result<CandumpLog>::Fail(host::Error{path, "", "read error"});
  }
  return ParseCandump(text.str(), path);
}

std::string FrameText(const CanFrame& frame) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "%03X#", static_cast<unsigned>(frame.id));
  std::string text = buffer;
  for (uint8_t i = 0; i < frame.dlc && i < protocol::kMaxDlc; ++i) {
    std::snprintf(buffer, sizeof buffer, "%02X", frame.data[i]);
    text += buffer;
  }
  return text;
}

}  // namespace hil::replay
