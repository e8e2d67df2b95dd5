// Keeps common/protocol/hil_bench.dbc and the C++ codec in agreement: a small
// DBC reader (BO_/SG_/BA_ "E2EDataId"/VERSION lines) extracts every signal from
// frames built by the C++ encoder, using only the DBC's start bit, length,
// sign, factor and offset, and compares with the message fields.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/protocol/messages.hpp"

#ifndef HIL_DBC_PATH
#error "HIL_DBC_PATH must name common/protocol/hil_bench.dbc"
#endif

namespace hil::protocol {
namespace {

struct DbcSignal {
  std::string name;
  unsigned start = 0;
  unsigned length = 0;
  bool little_endian = true;
  bool is_signed = false;
  double factor = 1.0;
  double offset = 0.0;
  double min = 0.0;
  double max = 0.0;
  std::string unit;
};

struct DbcMessage {
  uint32_t id = 0;
  std::string name;
  unsigned dlc = 0;
  std::string transmitter;
  std::vector<DbcSignal> signals;
  long data_id = -1;
};

struct Dbc {
  std::string version;
  std::map<uint32_t, DbcMessage> messages;
};

Dbc ReadDbc(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  const std::regex version_re(R"re(^VERSION\s+"([^"]*)")re");
  const std::regex bo_re(R"re(^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+))re");
  const std::regex sg_re(
      R"re(^\s+SG_\s+(\w+)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(([^,]+),([^)]+)\)\s*\[([^|]+)\|([^\]]+)\]\s*"([^"]*)"\s*(.*)$)re");
  const std::regex ba_re(R"re(^BA_\s+"E2EDataId"\s+BO_\s+(\d+)\s+(\d+)\s*;)re");
  Dbc dbc;
  DbcMessage* current = nullptr;
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, version_re)) {
      dbc.version = m[1];
    } else if (std::regex_search(line, m, bo_re)) {
      DbcMessage msg;
      msg.id = static_cast<uint32_t>(std::stoul(m[1]));
      msg.name = m[2];
      msg.dlc = static_cast<unsigned>(std::stoul(m[3]));
      msg.transmitter = m[4];
      current = &(dbc.messages[msg.id] = msg);
    } else if (std::regex_search(line, m, sg_re)) {
      EXPECT_NE(current, nullptr) << "SG_ outside BO_: " << line;
      if (current == nullptr) continue;
      DbcSignal s;
      s.name = m[1];
      s.start = static_cast<unsigned>(std::stoul(m[2]));
      s.length = static_cast<unsigned>(std::stoul(m[3]));
      s.little_endian = m[4] == "1";
      s.is_signed = m[5] == "-";
      s.factor = std::stod(m[6]);
      s.offset = std::stod(m[7]);
      s.min = std::stod(m[8]);
      s.max = std::stod(m[9]);
      s.unit = m[10];
      current->signals.push_back(s);
    } else if (std::regex_search(line, m, ba_re)) {
      dbc.messages[static_cast<uint32_t>(std::stoul(m[1]))].data_id = std::stol(m[2]);
    } else if (line.empty()) {
      current = nullptr;
    }
  }
  return dbc;
}

const Dbc& TheDbc() {
  static const Dbc dbc = ReadDbc(HIL_DBC_PATH);
  return dbc;
}

/// The DBC's view of one signal of a frame: Intel bit numbering only.
double Extract(const DbcSignal& s, const CanFrame& frame) {
  uint64_t word = 0;
  for (int i = 7; i >= 0; --i) word = (word << 8) | frame.data[static_cast<std::size_t>(i)];
  const uint64_t mask = s.length >= 64 ? ~uint64_t{0} : ((uint64_t{1} << s.length) - 1);
  const uint64_t u = (word >> s.start) & mask;
  double raw = static_cast<double>(u);
  if (s.is_signed && (u >> (s.length - 1)) != 0) raw -= std::ldexp(1.0, static_cast<int>(s.length));
  return raw * s.factor + s.offset;
}

using Signals = std::map<std::string, double>;

double Bit(uint8_t flags, int bit) { return (flags >> bit) & 1; }

Signals Expected(const CanFrame& f, const StateMsg& m) {
  return {{"Crc", f.data[0]},
          {"Counter", m.counter},
          {"Position", m.position_rad},
          {"Velocity", m.velocity_rad_s}};
}
Signals Expected(const CanFrame& f, const CommandMsg& m) {
  return {{"Crc", f.data[0]},
          {"Counter", m.counter},
          {"EchoCounter", m.echo_counter},
          {"U", m.u_Nm},
          {"SafeState", Bit(m.flags, 0)},
          {"StateStale", Bit(m.flags, 1)},
          {"InputRejected", Bit(m.flags, 2)},
          {"Overrun", Bit(m.flags, 3)}};
}
Signals Expected(const CanFrame& f, const FaultInjectMsg& m) {
  return {{"Crc", f.data[0]},
          {"Counter", m.counter},
          {"Mode", static_cast<double>(m.mode)},
          {"Delta", m.delta}};  // mode 0 sends and decodes 1.0
}
Signals Expected(const CanFrame& f, const RunControlMsg& m) {
  return {{"Crc", f.data[0]},
          {"Counter", m.counter},
          {"Command", static_cast<double>(m.command)},
          {"PeriodNs", m.period_ns}};
}
Signals Expected(const CanFrame& f, const PlantStatusMsg& m) {
  return {{"Crc", f.data[0]},
          {"Counter", m.counter},
          {"Mode", static_cast<double>(m.mode)},
          {"Step", m.step},
          {"ActuatorSaturated", Bit(m.flags, 0)},
          {"DeltaOverride", Bit(m.flags, 1)},
          {"E2eErrors", Bit(m.flags, 2)},
          {"ProtocolVersion", m.protocol_version}};
}
Signals Expected(const CanFrame& f, const FirmwareStatusMsg& m) {
  return {{"Crc", f.data[0]},
          {"Counter", m.counter},
          {"TaskState", static_cast<double>(m.task_state)},
          {"RejectedFrames", m.rejected_frames},
          {"Overruns", m.overruns},
          {"SafeState", Bit(m.flags, 0)},
          {"StateStale", Bit(m.flags, 1)},
          {"InputRejected", Bit(m.flags, 2)},
          {"Overrun", Bit(m.flags, 3)},
          {"ProtocolVersion", m.protocol_version}};
}

/// Encodes msg, decodes it with C++, extracts every DBC signal and compares.
template <typename Msg>
void ExpectDbcAgrees(const Msg& msg, uint8_t node) {
  CanFrame frame;
  ASSERT_EQ(Encode(msg, node, frame), EncodeStatus::kOk);
  Msg decoded{};
  ASSERT_EQ(Decode(frame, decoded), DecodeStatus::kOk);
  const uint32_t node0_id = frame.id & ~uint32_t{0x0F};
  const auto it = TheDbc().messages.find(node0_id);
  ASSERT_NE(it, TheDbc().messages.end()) << "no BO_ " << node0_id << " in the DBC";
  const DbcMessage& dbc = it->second;
  ASSERT_EQ(frame.dlc, dbc.dlc) << dbc.name;
  const Signals expected = Expected(frame, decoded);
  std::set<std::string> seen;
  for (const DbcSignal& s : dbc.signals) {
    ASSERT_TRUE(expected.count(s.name)) << dbc.name << "." << s.name << " has no C++ field";
    seen.insert(s.name);
    const double from_dbc = Extract(s, frame);
    // factor * raw (DBC) and raw / scale (C++) may differ in the last ulp.
    EXPECT_NEAR(from_dbc, expected.at(s.name), std::fabs(s.factor) * 1e-6 + 1e-12)
        << dbc.name << "." << s.name;
  }
  EXPECT_EQ(seen.size(), expected.size()) << dbc.name << ": a C++ field has no DBC signal";
}

TEST(DbcAgreementTest, VersionLineNamesTheProtocolVersion) {
  const std::string& v = TheDbc().version;
  ASSERT_FALSE(v.empty());
  EXPECT_EQ(v.substr(v.rfind(' ') + 1), std::to_string(kProtocolVersion));
}

TEST(DbcAgreementTest, EveryMessageIdDlcNameAndDataIdMatchTheCppConstants) {
  const Dbc& dbc = TheDbc();
  EXPECT_EQ(dbc.messages.size(), kMessages.size());
  for (const MessageInfo& info : kMessages) {
    const auto it = dbc.messages.find(MakeCanId(info.id, 0));
    ASSERT_NE(it, dbc.messages.end()) << info.name << " missing from the DBC";
    EXPECT_EQ(it->second.name, info.name);
    EXPECT_EQ(it->second.dlc, info.dlc) << info.name;
    EXPECT_EQ(it->second.data_id, info.data_id) << info.name;
  }
}

TEST(DbcAgreementTest, SignalsAreIntelFitTheDlcAndDoNotOverlap) {
  for (const auto& [id, msg] : TheDbc().messages) {
    uint64_t used = 0;
    for (const DbcSignal& s : msg.signals) {
      EXPECT_TRUE(s.little_endian) << msg.name << "." << s.name;
      ASSERT_GE(s.length, 1U);
      ASSERT_LE(s.start + s.length, 8 * msg.dlc) << msg.name << "." << s.name;
      const uint64_t mask = (s.length >= 64 ? ~uint64_t{0} : ((uint64_t{1} << s.length) - 1))
                            << s.start;
      EXPECT_EQ(used & mask, 0U) << msg.name << "." << s.name << " overlaps";
      used |= mask;
    }
    // Every frame starts with the E2E header.
    ASSERT_GE(msg.signals.size(), 2U);
    EXPECT_EQ(msg.signals[0].name, "Crc");
    EXPECT_EQ(msg.signals[0].start, 0U);
    EXPECT_EQ(msg.signals[1].name, "Counter");
    EXPECT_EQ(msg.signals[1].start, 8U);
    EXPECT_EQ(msg.signals[1].length, 4U);
  }
}

TEST(DbcAgreementTest, RandomMessagesDecodeTheSameThroughTheDbc) {
  std::mt19937_64 rng(42);
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  auto nibble = [&rng]() { return static_cast<uint8_t>(rng() & 0x0F); };
  auto node = [&rng]() { return static_cast<uint8_t>(rng() % 16); };
  for (int i = 0; i < 3000; ++i) {
    ExpectDbcAgrees(StateMsg{uniform(-134.2, 134.2), uniform(-838.8, 838.8), nibble()}, node());
    ExpectDbcAgrees(CommandMsg{uniform(-2147.0, 2147.0), nibble(), nibble(), nibble()}, node());
    ExpectDbcAgrees(
        FaultInjectMsg{(rng() & 1) ? FaultMode::kOverrideDelta : FaultMode::kFollowSchedule,
                       uniform(1e-4, 1.0), nibble()},
        node());
    ExpectDbcAgrees(RunControlMsg{static_cast<RunCommand>(1 + rng() % 3),
                                  static_cast<uint32_t>(1 + rng() % 0xFFFFFFFEULL), nibble()},
                    node());
    ExpectDbcAgrees(PlantStatusMsg{static_cast<PlantMode>(rng() % 4), static_cast<uint32_t>(rng()),
                                   static_cast<uint8_t>(rng() & 0x07), kProtocolVersion, nibble()},
                    node());
    ExpectDbcAgrees(
        FirmwareStatusMsg{static_cast<TaskState>(rng() % 3), static_cast<uint16_t>(rng()),
                          static_cast<uint16_t>(rng()), nibble(), kProtocolVersion, nibble()},
        node());
    if (HasFatalFailure()) return;
  }
}

TEST(DbcAgreementTest, LimitsOfTheScaledSignalsMatchTheFieldRanges) {
  // The DBC [min|max] of the scaled signals are the field limits of messages.hpp.
  const auto& msgs = TheDbc().messages;
  auto signal = [&msgs](uint32_t id, const std::string& name) {
    for (const DbcSignal& s : msgs.at(id).signals) {
      if (s.name == name) return s;
    }
    ADD_FAILURE() << "no signal " << name;
    return DbcSignal{};
  };
  const DbcSignal pos = signal(0x010, "Position");
  EXPECT_DOUBLE_EQ(pos.min, kPositionRawMin / kPositionScale);
  EXPECT_DOUBLE_EQ(pos.max, kPositionRawMax / kPositionScale);
  const DbcSignal vel = signal(0x010, "Velocity");
  EXPECT_DOUBLE_EQ(vel.min, kVelocityRawMin / kVelocityScale);
  EXPECT_DOUBLE_EQ(vel.max, kVelocityRawMax / kVelocityScale);
  const DbcSignal u = signal(0x020, "U");
  EXPECT_DOUBLE_EQ(u.min, kTorqueRawMin / kTorqueScale);
  EXPECT_DOUBLE_EQ(u.max, kTorqueRawMax / kTorqueScale);
  EXPECT_DOUBLE_EQ(signal(0x030, "Delta").min, kDeltaRawMin / kDeltaScale);
  EXPECT_DOUBLE_EQ(signal(0x030, "Delta").max, kDeltaRawMax / kDeltaScale);
  EXPECT_DOUBLE_EQ(signal(0x040, "PeriodNs").min, 1.0);
}

}  // namespace
}  // namespace hil::protocol
