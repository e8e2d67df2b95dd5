// Keeps common/protocol/hil_bench.dbc and the C++ codec in agreement. The bit
// positions live in two places only, the field tables of messages.hpp
// (kMessages[i].fields) and the DBC, and this test binds them:
//  - every message's id, name, DLC and E2E data id, and every signal's start
//    bit, length, signedness, factor (= 1 / scale), offset (0) and [min|max]
//    (= raw limits / scale) are the table's;
//  - frames built by the C++ encoder, read with only the DBC's description,
//    give the values the C++ decoder gives (the struct members go with the
//    right signals).
// A small DBC reader (VERSION, BO_, SG_, BA_ "E2EDataId" lines), hand-written
// tokens rather than <regex>.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "common/protocol/message_catalogue.hpp"
#include "common/protocol/message_codec.hpp"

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

/// The words of a DBC line: white space and the punctuation : | @ ( ) [ ] , ;
/// separate them; a "quoted string" is one word (without the quotes, possibly
/// empty). `SG_ U : 16|32@1- (0.000001,0) [-2147.483648|2147.483647] "N.m" PLANT`
/// gives SG_, U, 16, 32, 1-, 0.000001, 0, -2147.483648, 2147.483647, N.m, PLANT.
std::vector<std::string> Tokens(std::string_view line) {
  constexpr std::string_view kSeparators = ":|@()[],;";
  std::vector<std::string> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    const char c = line[i];
    if (std::isspace(static_cast<unsigned char>(c)) != 0 ||
        kSeparators.find(c) != std::string_view::npos) {
      ++i;
    } else if (c == '"') {
      const std::size_t close = line.find('"', i + 1);
      const std::size_t end = close == std::string_view::npos ? line.size() : close;
      tokens.emplace_back(line.substr(i + 1, end - i - 1));
      i = end + 1;
    } else {
      std::size_t end = i;
      while (end < line.size() && std::isspace(static_cast<unsigned char>(line[end])) == 0 &&
             kSeparators.find(line[end]) == std::string_view::npos && line[end] != '"') {
        ++end;
      }
      tokens.emplace_back(line.substr(i, end - i));
      i = end;
    }
  }
  return tokens;
}

unsigned Unsigned(const std::string& word) { return static_cast<unsigned>(std::stoul(word)); }

Dbc ReadDbc(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  Dbc dbc;
  DbcMessage* current = nullptr;
  std::string line;
  while (std::getline(in, line)) {
    const std::vector<std::string> t = Tokens(line);
    if (t.empty()) {
      current = nullptr;  // a blank line ends a BO_ block
    } else if (t[0] == "VERSION" && t.size() >= 2) {
      dbc.version = t[1];
    } else if (t[0] == "BO_" && t.size() >= 5) {
      DbcMessage msg;
      msg.id = Unsigned(t[1]);
      msg.name = t[2];
      msg.dlc = Unsigned(t[3]);
      msg.transmitter = t[4];
      current = &(dbc.messages[msg.id] = msg);
    } else if (t[0] == "SG_") {
      // SG_ name start length order+sign factor offset min max unit receivers...
      EXPECT_GE(t.size(), 10U) << "short SG_ line: " << line;
      EXPECT_NE(current, nullptr) << "SG_ outside BO_: " << line;
      if (current == nullptr || t.size() < 10) continue;
      DbcSignal s;
      s.name = t[1];
      s.start = Unsigned(t[2]);
      s.length = Unsigned(t[3]);
      EXPECT_EQ(t[4].size(), 2U) << line;
      s.little_endian = t[4][0] == '1';
      s.is_signed = t[4].back() == '-';
      s.factor = std::stod(t[5]);
      s.offset = std::stod(t[6]);
      s.min = std::stod(t[7]);
      s.max = std::stod(t[8]);
      s.unit = t[9];
      current->signals.push_back(s);
    } else if (t[0] == "BA_" && t.size() >= 5 && t[1] == "E2EDataId" && t[2] == "BO_") {
      dbc.messages[Unsigned(t[3])].data_id = std::stol(t[4]);
    }
  }
  return dbc;
}

const Dbc& TheDbc() {
  static const Dbc dbc = ReadDbc(HIL_DBC_PATH);
  return dbc;
}

TEST(DbcTokensTest, SplitsOnPunctuationAndKeepsQuotedWords) {
  const std::vector<std::string> t =
      Tokens(R"( SG_ U : 16|32@1- (0.000001,0) [-2147.483648|2147.483647] "N.m" PLANT,TOOL)");
  const std::vector<std::string> expected = {"SG_",          "U",           "16",  "32",
                                             "1-",           "0.000001",      "0",   "-2147.483648",
                                             "2147.483647", "N.m",         "PLANT", "TOOL"};
  EXPECT_EQ(t, expected);
  EXPECT_EQ(Tokens(R"(BA_ "E2EDataId" BO_ 16 45313;)"),
            (std::vector<std::string>{"BA_", "E2EDataId", "BO_", "16", "45313"}));
  EXPECT_EQ(Tokens(R"(x "" y)"), (std::vector<std::string>{"x", "", "y"}));
}

/// The DBC signals a table field stands for: itself, or a flags byte's named bits.
std::vector<DbcSignal> SignalsOf(const FieldInfo& field) {
  if (!field.is_flags()) {
    DbcSignal s;
    s.name = field.name;
    s.start = field.start;
    s.length = field.length;
    s.is_signed = field.is_signed;
    s.factor = 1.0 / field.scale;
    s.min = static_cast<double>(field.raw_min) / field.scale;
    s.max = static_cast<double>(field.raw_max) / field.scale;
    return {s};
  }
  std::vector<DbcSignal> bits;
  for (uint8_t i = 0; i < field.bit_count; ++i) {
    DbcSignal s;
    s.name = field.bit_names[i];
    s.start = field.start + i;
    s.length = 1;
    s.max = 1.0;
    bits.push_back(s);
  }
  return bits;
}

TEST(DbcAgreementTest, EverySignalIsTheFieldTablesBitForBit) {
  for (const MessageInfo& info : kMessages) {
    const auto it = TheDbc().messages.find(MakeCanId(info.id, 0));
    ASSERT_NE(it, TheDbc().messages.end()) << info.name << " missing from the DBC";
    const std::vector<DbcSignal>& dbc = it->second.signals;
    std::vector<DbcSignal> table;
    for (const FieldInfo& field : info.fields) {
      for (const DbcSignal& s : SignalsOf(field)) table.push_back(s);
    }
    ASSERT_EQ(dbc.size(), table.size()) << info.name << ": DBC and field table differ in signals";
    for (std::size_t i = 0; i < table.size(); ++i) {
      const DbcSignal& want = table[i];
      const DbcSignal& got = dbc[i];
      const std::string where = std::string(info.name) + "." + want.name;
      EXPECT_EQ(got.name, want.name) << info.name << " signal " << i;
      EXPECT_EQ(got.start, want.start) << where;
      EXPECT_EQ(got.length, want.length) << where;
      EXPECT_EQ(got.is_signed, want.is_signed) << where;
      EXPECT_TRUE(got.little_endian) << where;
      EXPECT_DOUBLE_EQ(got.factor, want.factor) << where;
      EXPECT_EQ(got.offset, 0.0) << where;
      EXPECT_DOUBLE_EQ(got.min, want.min) << where;
      EXPECT_DOUBLE_EQ(got.max, want.max) << where;
    }
  }
}

TEST(DbcAgreementTest, FieldTablesAreSoundEncodings) {
  for (const MessageInfo& info : kMessages) {
    ASSERT_GE(info.fields.size(), 2U);
    EXPECT_STREQ(info.fields[0].name, "Crc");
    EXPECT_STREQ(info.fields[1].name, "Counter");
    uint64_t used = 0;
    for (const FieldInfo& f : info.fields) {
      const std::string where = std::string(info.name) + "." + f.name;
      ASSERT_GE(f.length, 1U) << where;
      ASSERT_LE(f.start + f.length, 8U * info.dlc) << where;
      const uint64_t mask = ((uint64_t{1} << f.length) - 1U) << f.start;
      EXPECT_EQ(used & mask, 0U) << where << " overlaps";
      used |= mask;
      EXPECT_LE(f.raw_min, f.raw_max) << where;
      const int64_t lo = f.is_signed ? -(int64_t{1} << (f.length - 1)) : 0;
      const int64_t hi = f.is_signed ? (int64_t{1} << (f.length - 1)) - 1
                                     : static_cast<int64_t>((uint64_t{1} << f.length) - 1U);
      EXPECT_GE(f.raw_min, lo) << where << ": limit outside the field";
      EXPECT_LE(f.raw_max, hi) << where << ": limit outside the field";
      // Scales are exact powers of ten (decode = raw / 10^k, one IEEE division).
      double p = 1.0;
      while (p < f.scale) p *= 10.0;
      EXPECT_EQ(p, f.scale) << where;
      EXPECT_LE(f.bit_count, f.length) << where;
    }
  }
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
          {"Overrun", Bit(m.flags, 3)},
          {"StateDigest", m.state_digest}};
}
Signals Expected(const CanFrame& f, const FaultInjectMsg& m) {
  return {{"Crc", f.data[0]},
          {"Counter", m.counter},
          {"Mode", static_cast<double>(m.mode)},
          {"Delta", m.delta},  // modes 0 and 2 send and decode 1.0
          {"LossShare", m.loss_share}};  // modes 0 and 1 send and decode 0
}
Signals Expected(const CanFrame& f, const RunControlMsg& m) {
  return {{"Crc", f.data[0]},
          {"Counter", m.counter},
          {"RunCommand", static_cast<double>(m.command)},
          {"PeriodNs", m.period_ns},
          {"RunNonce", m.run_nonce}};
}
Signals Expected(const CanFrame& f, const PlantStatusMsg& m) {
  return {{"Crc", f.data[0]},
          {"Counter", m.counter},
          {"Mode", static_cast<double>(m.mode)},
          {"Step", m.step},
          {"ActuatorSaturated", Bit(m.flags, 0)},
          {"DeltaOverride", Bit(m.flags, 1)},
          {"E2eErrors", Bit(m.flags, 2)},
          {"CommandTimeout", Bit(m.flags, 3)},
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

TEST(DbcAgreementTest, NotAvailableValuesAreTheDbcsValEntries) {
  std::ifstream in(HIL_DBC_PATH);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  int fields = 0;
  for (const MessageInfo& info : kMessages) {
    for (const FieldInfo& f : info.fields) {
      if (!f.has_not_available) continue;
      ++fields;
      const std::string val = "VAL_ " + std::to_string(MakeCanId(info.id, 0)) + " " + f.name +
                              " " + std::to_string(f.raw_min - 1) + " \"NotAvailable\" ;";
      EXPECT_NE(text.find(val), std::string::npos) << "missing from the DBC: " << val;
      EXPECT_EQ(f.raw_min - 1, f.is_signed ? -(int64_t{1} << (f.length - 1)) : -1)
          << f.name << ": NotAvailable is the field's lowest value";
    }
  }
  EXPECT_EQ(fields, 2) << "State Position and Velocity";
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

TEST(DbcAgreementTest, RandomMessagesDecodeTheSameThroughTheDbc) {
  std::mt19937_64 rng(42);
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  auto nibble = [&rng]() { return static_cast<uint8_t>(rng() & 0x0F); };
  auto node = [&rng]() { return static_cast<uint8_t>(rng() % 16); };
  for (int i = 0; i < 3000; ++i) {
    ExpectDbcAgrees(StateMsg{uniform(-134.2, 134.2), uniform(-838.8, 838.8), nibble()}, node());
    ExpectDbcAgrees(CommandMsg{uniform(-2147.0, 2147.0), nibble(), nibble(), nibble(),
                               static_cast<uint8_t>(rng())},
                    node());
    ExpectDbcAgrees(
        FaultInjectMsg{static_cast<FaultMode>(rng() % 3), uniform(1e-4, 1.0), nibble(),
                       uniform(0.0, 1.0)},
        node());
    ExpectDbcAgrees(RunControlMsg{static_cast<RunCommand>(1 + rng() % 3),
                                  static_cast<uint32_t>(1 + rng() % 0xFFFFFFFEULL), nibble(),
                                  static_cast<uint16_t>(rng())},
                    node());
    ExpectDbcAgrees(PlantStatusMsg{static_cast<PlantMode>(rng() % 4), static_cast<uint32_t>(rng()),
                                   static_cast<uint8_t>(rng() & 0x0F), kProtocolVersion, nibble()},
                    node());
    ExpectDbcAgrees(
        FirmwareStatusMsg{static_cast<TaskState>(rng() % 3), static_cast<uint16_t>(rng()),
                          static_cast<uint16_t>(rng()), nibble(), kProtocolVersion, nibble()},
        node());
    if (HasFatalFailure()) return;
  }
}

// --- the DBC as third-party tools read it ------------------------------------

std::vector<std::string> DbcLines() {
  std::ifstream in(HIL_DBC_PATH);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A plain decimal: [-]digits[.digits] (parsers that do not take 1E-006 exist:
// they dropped State.Position and Command.U).
bool PlainDecimal(const std::string& w) {
  std::size_t i = (!w.empty() && w[0] == '-') ? 1 : 0;
  bool digits = false, dot = false;
  for (; i < w.size(); ++i) {
    if (std::isdigit(static_cast<unsigned char>(w[i])) != 0) {
      digits = true;
    } else if (w[i] == '.' && !dot) {
      dot = true;
    } else {
      return false;
    }
  }
  return digits;
}

TEST(DbcForThirdPartyToolsTest, FactorsOffsetsAndLimitsArePlainDecimals) {
  EXPECT_TRUE(PlainDecimal("0.000001"));
  EXPECT_FALSE(PlainDecimal("1E-006"));
  for (const std::string& line : DbcLines()) {
    const std::vector<std::string> t = Tokens(line);
    if (t.empty() || t[0] != "SG_" || t.size() < 9) continue;
    for (std::size_t i = 5; i <= 8; ++i) {
      EXPECT_TRUE(PlainDecimal(t[i])) << "'" << t[i] << "' in: " << line;
    }
  }
}

TEST(DbcForThirdPartyToolsTest, EveryMessageAndSignalHasAComment) {
  std::set<std::string> commented;  // "16" for a message, "16 Crc" for a signal
  for (const std::string& line : DbcLines()) {
    const std::vector<std::string> t = Tokens(line);
    if (t.size() >= 4 && t[0] == "CM_" && t[1] == "BO_") commented.insert(t[2]);
    if (t.size() >= 5 && t[0] == "CM_" && t[1] == "SG_") commented.insert(t[2] + " " + t[3]);
  }
  for (const auto& [id, msg] : TheDbc().messages) {
    EXPECT_EQ(commented.count(std::to_string(id)), 1U) << msg.name << " has no CM_ BO_";
    for (const DbcSignal& sig : msg.signals) {
      EXPECT_EQ(commented.count(std::to_string(id) + " " + sig.name), 1U)
          << msg.name << "." << sig.name << " has no CM_ SG_";
    }
  }
}

TEST(DbcForThirdPartyToolsTest, NamesAreUniqueAndNoSignalIsNamedLikeAMessage) {
  std::set<std::string> messages;
  for (const auto& [id, msg] : TheDbc().messages) {
    EXPECT_TRUE(messages.insert(msg.name).second) << "message name " << msg.name << " twice";
  }
  for (const auto& [id, msg] : TheDbc().messages) {
    std::set<std::string> signals;
    for (const DbcSignal& sig : msg.signals) {
      EXPECT_TRUE(signals.insert(sig.name).second) << msg.name << "." << sig.name << " twice";
      EXPECT_EQ(messages.count(sig.name), 0U)
          << msg.name << "." << sig.name << " is also a message's name";
    }
  }
}

TEST(DbcForThirdPartyToolsTest, TheNodeIdSchemeIsExplainedInTheFileComment) {
  bool explained = false;
  for (const std::string& line : DbcLines()) {
    if (line.rfind("CM_ \"", 0) == 0 && line.find("message_id * 16 + node_id") != std::string::npos &&
        line.find("0..15") != std::string::npos) {
      explained = true;
    }
  }
  EXPECT_TRUE(explained) << "no CM_ \"...\" explains id = message_id * 16 + node_id";
}

}  // namespace
}  // namespace hil::protocol
