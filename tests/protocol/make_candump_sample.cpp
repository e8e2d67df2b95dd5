// Writes a candump -L log of protocol frames built with the C++ encoder (plus
// deliberately bad ones) and the values the C++ decoder gives for each, for
// the tools/decode-candump test:
//   make_candump_sample LOG EXPECTED
// EXPECTED has one line per frame: message,status,Signal=value;... (%.17g).
#include <cstdint>
#include <cstdio>
#include <string>

#include "common/protocol/messages.hpp"

namespace hil::protocol {
namespace {

struct Writer {
  std::FILE* log;
  std::FILE* expected;
  double time_s = 1700000000.0;

  void Frame(const CanFrame& frame, const char* message, const char* status,
             const std::string& signals) {
    time_s += 0.000125;
    std::fprintf(log, "(%.6f) vcan0 %03X#", time_s, static_cast<unsigned>(frame.id));
    for (uint8_t i = 0; i < frame.dlc; ++i) std::fprintf(log, "%02X", frame.data[i]);
    std::fprintf(log, "\n");
    std::fprintf(expected, "%s,%s,%s\n", message, status, signals.c_str());
  }
};

std::string Num(double x) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}
std::string Common(const CanFrame& f, uint8_t counter) {
  return "Crc=" + std::to_string(f.data[0]) + ";Counter=" + std::to_string(counter);
}
std::string Bit(uint8_t flags, int bit) { return std::to_string((flags >> bit) & 1); }

void State(Writer& w, const StateMsg& in, const char* status = "ok") {
  CanFrame f;
  (void)Encode(in, 0, f);
  StateMsg m;
  (void)Decode(f, m);
  w.Frame(f, "State", status,
          Common(f, m.counter) + ";Position=" + Num(m.position_rad) +
              ";Velocity=" + Num(m.velocity_rad_s));
}

void Command(Writer& w, const CommandMsg& in, uint8_t node = 0) {
  CanFrame f;
  (void)Encode(in, node, f);
  CommandMsg m;
  (void)Decode(f, m);
  w.Frame(f, "Command", "ok",
          Common(f, m.counter) + ";EchoCounter=" + std::to_string(m.echo_counter) + ";U=" +
              Num(m.u_Nm) + ";SafeState=" + Bit(m.flags, 0) + ";StateStale=" + Bit(m.flags, 1) +
              ";InputRejected=" + Bit(m.flags, 2) + ";Overrun=" + Bit(m.flags, 3));
}

int Run(const char* log_path, const char* expected_path) {
  Writer w{std::fopen(log_path, "w"), std::fopen(expected_path, "w")};
  if (w.log == nullptr || w.expected == nullptr) {
    std::fprintf(stderr, "cannot write %s / %s\n", log_path, expected_path);
    return 1;
  }
  CanFrame f;
  (void)Encode(RunControlMsg{RunCommand::kStartLockstep, 1000000, 0}, 0, f);
  w.Frame(f, "RunControl", "ok", Common(f, 0) + ";Command=1;PeriodNs=1000000");

  // 20 lockstep periods: counter wraps 15 -> 0.
  for (int k = 0; k < 20; ++k) {
    const auto counter = static_cast<uint8_t>(k % 16);
    State(w, StateMsg{-1.0 + 0.0123456789 * k, 3.14159 - 0.5 * k, counter});
    Command(w, CommandMsg{-2.5 + 0.3333333 * k, counter, counter,
                          static_cast<uint8_t>(k == 7 ? kFwFlagOverrun : 0)});
  }
  // The plant re-sends State 19 (no answer in time): a repeat, same content.
  State(w, StateMsg{-1.0 + 0.0123456789 * 19, 3.14159 - 0.5 * 19, 3}, "repeated");

  (void)Encode(FaultInjectMsg{FaultMode::kOverrideDelta, 0.25, 0}, 0, f);
  w.Frame(f, "FaultInject", "ok", Common(f, 0) + ";Mode=1;Delta=0.25");
  (void)Encode(FaultInjectMsg{FaultMode::kFollowSchedule, 0.0, 1}, 0, f);
  w.Frame(f, "FaultInject", "ok", Common(f, 1) + ";Mode=0;Delta=1");

  (void)Encode(PlantStatusMsg{PlantMode::kLockstep, 20, kPlantFlagDeltaOverride, 1, 0}, 0, f);
  w.Frame(f, "PlantStatus", "ok",
          Common(f, 0) +
              ";Mode=1;Step=20;ActuatorSaturated=0;DeltaOverride=1;E2eErrors=0;ProtocolVersion=1");
  (void)Encode(FirmwareStatusMsg{TaskState::kRunning, 3, 1, kFwFlagStateStale, 1, 0}, 2, f);
  w.Frame(f, "FirmwareStatus", "ok",
          Common(f, 0) +
              ";TaskState=1;RejectedFrames=3;Overruns=1;SafeState=0;StateStale=1;InputRejected=0;"
              "Overrun=0;ProtocolVersion=1");

  // Bad frames: never valid.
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
  f.dlc = 4;
  f.data[1] = 0x10;
  E2eProtect(kFaultInjectDataId, 2, f);
  w.Frame(f, "FaultInject", "out_of_range", "");
  // A jump of the State counter from 4 (the last good: 3) to 12.
  State(w, StateMsg{0.5, 0.5, 12}, "wrong_sequence");
  State(w, StateMsg{0.5, 0.5, 13});
  // Second node's commands are their own stream.
  Command(w, CommandMsg{1.0, 9, 9, 0}, 1);

  std::fclose(w.log);
  std::fclose(w.expected);
  return 0;
}

}  // namespace
}  // namespace hil::protocol

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s LOG EXPECTED\n", argv[0]);
    return 2;
  }
  return hil::protocol::Run(argv[1], argv[2]);
}
