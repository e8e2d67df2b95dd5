// Frames built and decoded by the C++ codec, for the tests of the Python codec
// (tools/hilbench/codec.py) and the tools on it (decode_candump_test.py):
//
//   make_candump_sample LOG EXPECTED CASES
//     LOG       a candump -L log: encoder frames plus deliberately bad ones
//     EXPECTED  per frame of LOG: message,status,Signal=value;... as the C++
//               decoder gives them (doubles %.17g, flags by their DBC bits)
//     CASES     per encoder call: message,node,status,ID#DATA,Signal=value;...
//               the values the encoder was given (after what the sender fixes,
//               e.g. FaultInject mode 0 -> delta 1.0; NaN, ties and values to
//               saturate included), its EncodeStatus and the frame it built
//   make_candump_sample --decode ID#DATA...
//     each frame decoded by C++, one EXPECTED-style line per frame (the status
//     is the DecodeStatus; no counter check).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

#include "common/protocol/messages.hpp"

namespace hil::protocol {
namespace {

std::string Num(double x) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

void Append(std::string& text, const FieldInfo& field, double value) {
  text += std::string(";") + field.name + "=" + Num(value);
}
template <typename T>
void Append(std::string& text, const FieldInfo& field, T value) {
  const auto raw = static_cast<uint64_t>(value);
  if (!field.is_flags()) {
    text += std::string(";") + field.name + "=" + std::to_string(raw);
    return;
  }
  for (uint8_t bit = 0; bit < field.bit_count; ++bit) {
    text += std::string(";") + field.bit_names[bit] + "=" + std::to_string((raw >> bit) & 1U);
  }
}

/// "Counter=..;Signal=..;..." of every field after the CRC, from the members.
template <typename Msg>
std::string Fields(const Msg& msg) {
  std::string text;
  internal::ForEachField(msg, [&text](auto field, const auto& member) {
    Append(text, decltype(field)::kField, member);
  });
  return text.substr(1);
}

template <typename Msg>
const char* NameOf() {
  return internal::Layout<Msg>::kInfo.name;
}

const char* ToText(EncodeStatus status) {
  switch (status) {
    case EncodeStatus::kOk:
      return "ok";
    case EncodeStatus::kSaturated:
      return "saturated";
    case EncodeStatus::kNotFinite:
      return "not_finite";
    case EncodeStatus::kBadNode:
      return "bad_node";
  }
  return "?";
}

std::string FrameText(const CanFrame& frame) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "%03X#", static_cast<unsigned>(frame.id));
  std::string text = buffer;
  for (uint8_t i = 0; i < frame.dlc; ++i) {
    std::snprintf(buffer, sizeof buffer, "%02X", frame.data[i]);
    text += buffer;
  }
  return text;
}

/// EXPECTED's signals of a decoded message: Crc, then the fields.
template <typename Msg>
std::string Decoded(const CanFrame& frame, const Msg& msg) {
  return "Crc=" + std::to_string(frame.data[0]) + ";" + Fields(msg);
}

struct Writer {
  std::FILE* log;
  std::FILE* expected;
  std::FILE* cases;
  double time_s = 1700000000.0;

  void Frame(const CanFrame& frame, const char* message, const char* status,
             const std::string& signals) {
    time_s += 0.000125;
    std::fprintf(log, "(%.6f) vcan0 %s\n", time_s, FrameText(frame).c_str());
    std::fprintf(expected, "%s,%s,%s\n", message, status, signals.c_str());
  }

  /// Encodes msg for CASES; returns the frame.
  template <typename Msg>
  CanFrame Case(const Msg& msg, uint8_t node) {
    CanFrame frame;
    const EncodeStatus status = Encode(msg, node, frame);
    Msg sent = msg;
    internal::Layout<Msg>::ToWire(sent);
    std::fprintf(cases, "%s,%u,%s,%s,%s\n", NameOf<Msg>(), node, ToText(status),
                 FrameText(frame).c_str(), Fields(sent).c_str());
    return frame;
  }

  /// Encodes msg (also for CASES), decodes it, writes frame and expected line.
  template <typename Msg>
  void Sample(const Msg& msg, uint8_t node = 0, const char* status = "ok") {
    const CanFrame frame = Case(msg, node);
    Msg decoded{};
    (void)Decode(frame, decoded);
    Frame(frame, NameOf<Msg>(), status, Decoded(frame, decoded));
  }
};

/// Encoder cases beyond the log: ties, limits, saturation, non-finite, random.
void EncoderCases(Writer& w) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const double edge[] = {0.0,    2.5e-6, -2.5e-6, 0.5e-6,  -0.5e-6,    1.5e-4,     -1.5e-4,
                         0.05,   0.15,   -0.35,   134.217727, -134.217728, 134.2177275, 200.0,
                         -1e4,   838.8607, -838.8608, 2147.483647, -2147.483648, 1e9,
                         nan,    inf,    -inf,    5e-324,  -0.0};
  for (const double x : edge) {
    (void)w.Case(StateMsg{x, x, 3}, 0);
    (void)w.Case(StateMsg{-x, x * 0.01, 17}, 4);
    (void)w.Case(CommandMsg{x, 5, 12, kFwFlagSafeState | kFwFlagOverrun}, 1);
    (void)w.Case(FaultInjectMsg{FaultMode::kOverrideDelta, x, 2}, 0);
    (void)w.Case(FaultInjectMsg{FaultMode::kOverrideDelta, x * 1e-3, 9}, 7);
    (void)w.Case(FaultInjectMsg{FaultMode::kFollowSchedule, x, 1, x}, 0);
    (void)w.Case(FaultInjectMsg{FaultMode::kOverrideLinkLoss, x, 6, x}, 3);
  }
  std::mt19937_64 rng(11);
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  auto nibble = [&rng]() { return static_cast<uint8_t>(rng() & 0x0F); };
  for (int i = 0; i < 300; ++i) {
    const auto node = static_cast<uint8_t>(rng() % 16);
    (void)w.Case(StateMsg{uniform(-140, 140), uniform(-900, 900), nibble()}, node);
    (void)w.Case(CommandMsg{uniform(-2200, 2200), nibble(), nibble(), nibble()}, node);
    (void)w.Case(FaultInjectMsg{FaultMode::kOverrideDelta, uniform(-0.1, 1.1), nibble()}, node);
    (void)w.Case(
        FaultInjectMsg{FaultMode::kOverrideLinkLoss, 1.0, nibble(), uniform(-0.1, 1.1)}, node);
    (void)w.Case(RunControlMsg{static_cast<RunCommand>(1 + rng() % 3),
                               static_cast<uint32_t>(rng()), nibble()},
                 node);
    (void)w.Case(PlantStatusMsg{static_cast<PlantMode>(rng() % 4), static_cast<uint32_t>(rng()),
                                static_cast<uint8_t>(rng() & 0x07), 0, nibble()},
                 node);
    (void)w.Case(FirmwareStatusMsg{static_cast<TaskState>(rng() % 3),
                                   static_cast<uint16_t>(rng()), static_cast<uint16_t>(rng()),
                                   nibble(), 0, nibble()},
                 node);
  }
}

int Run(const char* log_path, const char* expected_path, const char* cases_path) {
  Writer w{std::fopen(log_path, "w"), std::fopen(expected_path, "w"),
           std::fopen(cases_path, "w")};
  if (w.log == nullptr || w.expected == nullptr || w.cases == nullptr) {
    std::fprintf(stderr, "cannot write %s / %s / %s\n", log_path, expected_path, cases_path);
    return 1;
  }
  w.Sample(RunControlMsg{RunCommand::kStartLockstep, 1000000, 0});

  // 20 lockstep periods: counter wraps 15 -> 0.
  for (int k = 0; k < 20; ++k) {
    const auto counter = static_cast<uint8_t>(k % 16);
    w.Sample(StateMsg{-1.0 + 0.0123456789 * k, 3.14159 - 0.5 * k, counter});
    w.Sample(CommandMsg{-2.5 + 0.3333333 * k, counter, counter,
                        static_cast<uint8_t>(k == 7 ? kFwFlagOverrun : 0)});
  }
  // The plant re-sends State 19 (no answer in time): a repeat, same content.
  w.Sample(StateMsg{-1.0 + 0.0123456789 * 19, 3.14159 - 0.5 * 19, 3}, 0, "repeated");

  w.Sample(FaultInjectMsg{FaultMode::kOverrideDelta, 0.25, 0});
  w.Sample(FaultInjectMsg{FaultMode::kFollowSchedule, 0.0, 1});
  w.Sample(FaultInjectMsg{FaultMode::kOverrideLinkLoss, 1.0, 2, 0.125});
  // The plant's sensor has no valid reading: Position and Velocity NotAvailable.
  w.Sample(StateMsg{std::numeric_limits<double>::quiet_NaN(),
                    std::numeric_limits<double>::quiet_NaN(), 0}, 5);
  w.Sample(PlantStatusMsg{PlantMode::kLockstep, 20, kPlantFlagDeltaOverride, 1, 0});
  w.Sample(FirmwareStatusMsg{TaskState::kRunning, 3, 1, kFwFlagStateStale, 1, 0}, 2);

  // Bad frames: never valid.
  CanFrame f;
  (void)Encode(StateMsg{1.0, 1.0, 4}, 0, f);
  f.data[0] ^= 0x01;
  w.Frame(f, "State", "bad_crc", "");
  (void)Encode(StateMsg{1.0, 1.0, 4}, 0, f);
  f.dlc = 7;
  w.Frame(f, "State", "bad_length", "");
  f = CanFrame{};
  f.id = 0x050;
  f.dlc = 2;
  w.Frame(f, "", "unknown_id", "");
  f = CanFrame{};  // FaultInject with delta raw 0: CRC right, value forbidden
  f.id = 0x030;
  f.dlc = 6;
  f.data[1] = 0x10;
  E2eProtect(kFaultInjectDataId, 2, f);
  w.Frame(f, "FaultInject", "out_of_range", "");
  // A jump of the State counter from 4 (the last good: 3) to 12.
  w.Sample(StateMsg{0.5, 0.5, 12}, 0, "wrong_sequence");
  w.Sample(StateMsg{0.5, 0.5, 13});
  // Second node's commands are their own stream.
  w.Sample(CommandMsg{1.0, 9, 9, 0}, 1);

  EncoderCases(w);
  std::fclose(w.log);
  std::fclose(w.expected);
  std::fclose(w.cases);
  return 0;
}

template <typename Msg>
void PrintDecoded(const CanFrame& frame) {
  Msg msg{};
  const DecodeStatus status = Decode(frame, msg);
  std::printf("%s,%s,%s\n", NameOf<Msg>(), ToString(status),
              status == DecodeStatus::kOk ? Decoded(frame, msg).c_str() : "");
}

/// Prints the frame decoded as the one of Msgs its id names; false if none.
template <typename... Msgs>
bool DecodeAs(const CanFrame& frame) {
  const MessageInfo* info = FindMessage(frame.id);
  return info != nullptr &&
         ((internal::Layout<Msgs>::kInfo.id == info->id && (PrintDecoded<Msgs>(frame), true)) ||
          ...);
}

/// `ID#DATA` (cansend) -> frame; false if it is not one.
bool ParseFrame(const std::string& text, CanFrame& frame) {
  const std::size_t hash = text.find('#');
  if (hash == std::string::npos || hash == 0 || (text.size() - hash - 1) % 2 != 0 ||
      text.size() - hash - 1 > 2U * kMaxDlc) {
    return false;
  }
  frame = CanFrame{};
  frame.id = static_cast<uint32_t>(std::strtoul(text.substr(0, hash).c_str(), nullptr, 16));
  frame.dlc = static_cast<uint8_t>((text.size() - hash - 1) / 2);
  for (uint8_t i = 0; i < frame.dlc; ++i) {
    const std::string byte = text.substr(hash + 1 + 2U * i, 2);
    frame.data[i] = static_cast<uint8_t>(std::strtoul(byte.c_str(), nullptr, 16));
  }
  return true;
}

int DecodeFrames(int count, char** texts) {
  for (int i = 0; i < count; ++i) {
    CanFrame frame;
    if (!ParseFrame(texts[i], frame)) {
      std::fprintf(stderr, "not a frame (ID#DATA): %s\n", texts[i]);
      return 2;
    }
    if (!DecodeAs<StateMsg, CommandMsg, FaultInjectMsg, RunControlMsg, PlantStatusMsg,
                  FirmwareStatusMsg>(frame)) {
      std::printf(",unknown_id,\n");
    }
  }
  return 0;
}

}  // namespace
}  // namespace hil::protocol

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "--decode") {
    return hil::protocol::DecodeFrames(argc - 2, argv + 2);
  }
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s LOG EXPECTED CASES | --decode ID#DATA...\n", argv[0]);
    return 2;
  }
  return hil::protocol::Run(argv[1], argv[2], argv[3]);
}
