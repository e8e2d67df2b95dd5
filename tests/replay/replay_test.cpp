// hil-replay's engine on lockstep records made without a bus
// (lockstep_record.hpp): a record replays bit-identical in each scalar, a
// record whose firmware ran other gains names the first period that differs,
// frames of other ids are skipped and bad ones reported, malformed lines are
// refused with file:line, and a run's scenario.json reads back as the
// controller side it was written from (a table reference with its rows).
#include "firmware/platform/linux/replay/replay.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/config/law_config.hpp"
#include "common/config/scenario.hpp"
#include "firmware/platform/linux/replay/candump_log.hpp"
#include "firmware/platform/linux/replay/replay_scenario.hpp"
#include "hil_plant/run/run_output.hpp"
#include "tests/replay/lockstep_record.hpp"

namespace hil::replay {
namespace {

using host::ScalarKind;
using replay_test::RecordLockstep;
using replay_test::RecordOptions;

const std::string kExample2 = std::string(HIL_SOURCE_DIR) + "/scenarios/paper/example2_spsd.toml";

config::Scenario Load(const std::string& path) {
  auto s = config::LoadScenario(path);
  EXPECT_TRUE(s) << s.error.Message();
  return *s;
}

config::Scenario WithOtherGains() {
  auto text = config::LoadScenarioText(
      [] {
        std::string t;
        FILE* f = std::fopen(kExample2.c_str(), "rb");
        char buf[4096];
        for (std::size_t n; f && (n = std::fread(buf, 1, sizeof buf, f)) > 0;) t.append(buf, n);
        if (f) std::fclose(f);
        const std::string from = "k_a = [6.5, 10.0, 8.0, 5.0]";
        t.replace(t.find(from), from.size(), "k_a = [6.5, 10.0, 8.0, 5.5]");
        return t;
      }(),
      "example2_other_gains.toml");
  EXPECT_TRUE(text) << text.error.Message();
  return *text;
}

CandumpLog Parse(const std::string& text) {
  auto log = ParseCandump(text, "record.log");
  EXPECT_TRUE(log) << log.error.Message();
  return *log;
}

ReplaySetup SetupFor(const config::ControllerSide& c) {
  ReplaySetup setup;
  const double rate = c.run.control_rate_hz;
  setup.task.law = config::LawConfigFor(c, 1.0 / rate);
  setup.task.node_id = static_cast<uint8_t>(c.run.node_id);
  setup.task.max_counter_gap = static_cast<uint8_t>(c.e2e.max_counter_gap);
  setup.task.expected_start = protocol::RunCommand::kStartLockstep;
  setup.task.expected_period_ns = static_cast<uint32_t>(std::llround(1e9 / rate));
  return setup;
}

ReplayReport ReplayAs(ScalarKind kind, const CandumpLog& log, const ReplaySetup& setup) {
  return host::WithScalar(kind, [&](auto tag) {
    using S = typename decltype(tag)::type;
    return Replay<S>(log, setup);
  });
}

// The recorded Commands' data bytes, in order.
std::vector<std::string> Commands(const CandumpLog& log) {
  std::vector<std::string> out;
  for (const LoggedFrame& f : log.frames) {
    if (protocol::MessageIdOf(f.frame.id) == static_cast<uint8_t>(protocol::MessageId::kCommand)) {
      out.push_back(FrameText(f.frame));
    }
  }
  return out;
}

TEST(Replay, Example2RecordReplaysBitIdenticalInEachScalar) {
  const config::Scenario s = Load(kExample2);
  for (const ScalarKind kind : {ScalarKind::kDouble, ScalarKind::kFloat, ScalarKind::kFixed}) {
    RecordOptions o;
    o.scalar = kind;
    const CandumpLog log = Parse(RecordLockstep(s, o));
    const ReplayReport r = ReplayAs(kind, log, SetupFor(s.controller));
    EXPECT_TRUE(r.started && r.stopped) << host::ToString(kind);
    EXPECT_EQ(r.states, 2000u);
    EXPECT_EQ(r.commands_recorded, 2000u);
    EXPECT_EQ(r.commands_replayed, 2000u);
    EXPECT_EQ(r.identical, 2000u) << host::ToString(kind);
    EXPECT_FALSE(r.first_difference.has_value());
    EXPECT_EQ(r.task.steps, 2000u);
  }
}

TEST(Replay, LossyLinkRecordReplaysIdentical) {
  // 10 % of the frames lost in the plant's fault stage: States never on the
  // bus (gaps in the counter the task's step index follows), Commands lost
  // after they were on the bus (the plant holds its last one).
  const config::Scenario s =
      Load(std::string(HIL_SOURCE_DIR) + "/scenarios/variants/example2_spsd_loss10.toml");
  const CandumpLog log = Parse(RecordLockstep(s, {}));
  const ReplayReport r = ReplayAs(ScalarKind::kDouble, log, SetupFor(s.controller));
  EXPECT_LT(r.task.steps, 1950u);  // lost States are periods never stepped on
  EXPECT_GT(r.task.state_e2e.lost_frames, 0u);
  EXPECT_EQ(r.commands_recorded, r.task.steps);
  EXPECT_EQ(r.commands_replayed, r.commands_recorded);
  EXPECT_EQ(r.identical, r.commands_recorded);
}

TEST(Replay, AnotherScalarThanTheRecordsDiffers) {
  const config::Scenario s = Load(kExample2);
  RecordOptions o;
  o.scalar = ScalarKind::kFixed;
  const CandumpLog log = Parse(RecordLockstep(s, o));
  const ReplayReport r = ReplayAs(ScalarKind::kDouble, log, SetupFor(s.controller));
  EXPECT_EQ(r.commands_replayed, 2000u);
  EXPECT_GT(r.differences, 0u);
  ASSERT_TRUE(r.first_difference.has_value());
  EXPECT_TRUE(r.first_difference->recorded && r.first_difference->replayed);
}

TEST(Replay, OtherGainsNameTheFirstDifferingPeriod) {
  const config::Scenario s = Load(kExample2);
  const CandumpLog original = Parse(RecordLockstep(s, {}));
  const CandumpLog other = Parse(RecordLockstep(WithOtherGains(), {}));
  // Independently: the first period whose recorded Commands differ between
  // the two runs (the States before it are the same in both).
  const std::vector<std::string> a = Commands(original), b = Commands(other);
  ASSERT_EQ(a.size(), b.size());
  std::size_t first = 0;
  while (first < a.size() && a[first] == b[first]) ++first;
  ASSERT_LT(first, a.size());
  ASSERT_GT(first, 0u);  // k_a acts through the estimates: not at period 0

  const ReplayReport r = ReplayAs(ScalarKind::kDouble, other, SetupFor(s.controller));
  ASSERT_TRUE(r.first_difference.has_value());
  const CommandDifference& d = *r.first_difference;
  EXPECT_EQ(d.period, first);
  EXPECT_EQ(d.index, first);
  EXPECT_EQ(FrameText(d.recorded_frame), b[first]);
  EXPECT_EQ(FrameText(d.replayed_frame), a[first]);
  EXPECT_EQ(r.commands_replayed, 2000u);
  EXPECT_LT(r.identical, 2000u);
  EXPECT_GE(r.identical, first);
  // The difference's record line holds the recorded Command.
  EXPECT_GT(d.line, 2 * first);
}

TEST(Replay, OtherFramesSkippedBadOnesReportedNotUsed) {
  const config::Scenario s = Load(kExample2);
  RecordOptions o;
  o.noise = true;
  const CandumpLog log = Parse(RecordLockstep(s, o));
  EXPECT_EQ(log.extended, 20u);
  EXPECT_EQ(log.remote, 20u);
  const ReplayReport r = ReplayAs(ScalarKind::kDouble, log, SetupFor(s.controller));
  EXPECT_EQ(r.identical, 2000u);
  EXPECT_EQ(r.differences, 0u);
  EXPECT_EQ(r.skipped, 60u);  // PlantStatus, FaultInject, node 3's State
  EXPECT_EQ(r.invalid_count, 20u);
  ASSERT_EQ(r.invalid.size(), kMaxListed);
  EXPECT_EQ(r.invalid[0].message, "State");
  EXPECT_EQ(r.invalid[0].reason, "bad_crc");
  const std::size_t line = r.invalid[0].line;
  ASSERT_GE(line, 1u);
  bool bad_crc = false;  // the line named holds the State with the flipped bit
  for (const LoggedFrame& f : log.frames) {
    protocol::StateRawMsg m{};
    if (f.line == line) bad_crc = protocol::Decode(f.frame, m) == protocol::DecodeStatus::kBadCrc;
  }
  EXPECT_TRUE(bad_crc);
  EXPECT_EQ(r.states, 2000u);  // the rejected ones are not fed
}

TEST(Replay, ForgedStateUnderAUsedCounterEndsTheRunAsInTheFirmware) {
  const config::Scenario s = Load(kExample2);
  std::string text = RecordLockstep(s, {});
  // After Command 99 (line 2 + 2 * 99 + 1 = 201): a State with a valid CRC
  // under State 99's counter and other values.
  protocol::CanFrame f{};
  (void)protocol::Encode(protocol::StateMsg{2.0, 0.0, protocol::CounterOf(99)}, 0, f);
  std::size_t at = 0;
  for (int line = 0; line < 201; ++line) at = text.find('\n', at) + 1;
  text.insert(at, "(1700000000.099500) vcan0 " + FrameText(f) + "\n");
  const ReplayReport r = ReplayAs(ScalarKind::kDouble, Parse(text), SetupFor(s.controller));
  EXPECT_TRUE(r.e2e_fault);
  EXPECT_EQ(r.task.state_conflicts, 1u);
  EXPECT_EQ(r.identical, 100u);
  ASSERT_TRUE(r.first_difference.has_value());
  EXPECT_EQ(r.first_difference->index, 100u);
  EXPECT_FALSE(r.first_difference->replayed);
  EXPECT_GT(r.after_stop, 0u);  // nothing after the fault is used
}

// The record's lines, each with its newline.
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t end = text.find('\n', at);
    lines.push_back(text.substr(at, end - at + 1));
    at = end + 1;
  }
  return lines;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& l : lines) text += l;
  return text;
}

TEST(Replay, ResentStatesAnsweredAsTheRecordShows) {
  // Line 1 the start, State k on line 2 + 2k, Command k on 3 + 2k. The plant
  // re-sends State 100 (line 202): before the firmware's Command 100, which
  // the firmware answered again (a); the same, drained in one wake-up with
  // one Command (b); after Command 100, answered with the held Command (c).
  const config::Scenario s = Load(kExample2);
  const std::vector<std::string> lines = Lines(RecordLockstep(s, {}));
  const std::string& state = lines[201];
  const std::string& command = lines[202];
  ASSERT_NE(state.find(" 010#"), std::string::npos);
  ASSERT_NE(command.find(" 020#"), std::string::npos);
  struct Case {
    const char* name;
    std::vector<std::string> inserted;  // after State 100
    uint64_t commands, repeats;
  };
  const Case cases[] = {
      {"a", {state, command}, 2001, 1}, {"b", {state}, 2000, 0}, {"c", {command, state}, 2001, 1}};
  for (const Case& c : cases) {
    std::vector<std::string> edited = lines;
    edited.insert(edited.begin() + 202, c.inserted.begin(), c.inserted.end());
    const ReplayReport r =
        ReplayAs(ScalarKind::kDouble, Parse(Join(edited)), SetupFor(s.controller));
    EXPECT_EQ(r.commands_recorded, c.commands) << c.name;
    EXPECT_EQ(r.identical, c.commands) << c.name;
    EXPECT_EQ(r.differences, 0u) << c.name;
    EXPECT_EQ(r.task.states_repeated, c.repeats) << c.name;
  }
}

TEST(Replay, RecordMissingCommandsIsNamed) {
  const config::Scenario s = Load(kExample2);
  // Line 1 the start, then State k on line 2 + 2k and Command k on 3 + 2k:
  // Commands 500 and 501 (lines 1003, 1005) not recorded.
  std::vector<std::string> lines = Lines(RecordLockstep(s, {}));
  ASSERT_EQ(lines[1002].substr(lines[1002].find(' ') + 1, 9), "vcan0 020");
  lines.erase(lines.begin() + 1004);
  lines.erase(lines.begin() + 1002);
  const ReplayReport r = ReplayAs(ScalarKind::kDouble, Parse(Join(lines)), SetupFor(s.controller));
  EXPECT_EQ(r.commands_recorded, 1998u);
  EXPECT_EQ(r.command_gaps, 1u);
  EXPECT_EQ(r.gap_line, 1005u);                     // Command 502, now two lines earlier
  EXPECT_EQ(r.gap_from, protocol::CounterOf(500));  // Command 499's counter: 500 mod 16
  EXPECT_EQ(r.gap_to, protocol::CounterOf(503));
}

TEST(Replay, CutRecordEndsWithAnUnrecordedCommand) {
  const config::Scenario s = Load(kExample2);
  std::string text = RecordLockstep(s, {});
  // Cut after State 1999: its Command and the stop are not in the record.
  for (int i = 0; i < 2; ++i) text.erase(text.rfind('\n', text.size() - 2) + 1);
  const ReplayReport r = ReplayAs(ScalarKind::kDouble, Parse(text), SetupFor(s.controller));
  EXPECT_EQ(r.commands_recorded, 1999u);
  EXPECT_EQ(r.commands_replayed, 2000u);
  EXPECT_EQ(r.identical, 1999u);
  ASSERT_TRUE(r.first_difference.has_value());
  EXPECT_FALSE(r.first_difference->recorded);
  EXPECT_TRUE(r.first_difference->replayed);
  EXPECT_EQ(r.first_difference->period, 1999u);
  EXPECT_FALSE(r.stopped);
}

TEST(Replay, NoStartOrARealTimeStartIsNotTaken) {
  const config::Scenario s = Load(kExample2);
  std::string text = RecordLockstep(s, {});
  const std::string no_start = text.substr(text.find('\n') + 1);
  ReplayReport r = ReplayAs(ScalarKind::kDouble, Parse(no_start), SetupFor(s.controller));
  EXPECT_FALSE(r.started);
  EXPECT_FALSE(r.start_seen);
  EXPECT_EQ(r.commands_replayed, 2000u);  // every recorded Command unanswered
  EXPECT_EQ(r.identical, 0u);

  protocol::CanFrame f{};
  (void)protocol::Encode(
      protocol::RunControlMsg{protocol::RunCommand::kStartRealTime, 1'000'000, 0, 1}, 0, f);
  r = ReplayAs(ScalarKind::kDouble, Parse("(1.000000) vcan0 " + FrameText(f) + "\n" + no_start),
               SetupFor(s.controller));
  EXPECT_FALSE(r.started);
  ASSERT_TRUE(r.start_seen);
  EXPECT_EQ(r.first_start.command, protocol::RunCommand::kStartRealTime);
}

TEST(Candump, MalformedLinesNameFileAndLine) {
  const std::string good = "(1700000000.000100) vcan0 010#0102\n";
  const std::pair<std::string, std::string> cases[] = {
      {"vcan0 010#0102", "no time stamp"},
      {"(17x.5) vcan0 010#0102", "not (SEC.USEC)"},
      {"(1.5) vcan0", "expected '(SEC.USEC) IFACE ID#DATA'"},
      {"(1.5) vcan0 01G#0102", "not hexadecimal"},
      {"(1.5) vcan0 010#010", "odd number"},
      {"(1.5) vcan0 010#010203040506070809", "longer than 8 bytes"},
      {"(1.5) vcan0 0100#01", "neither 3"},
      {"(1.5) vcan0 010#01 extra", "unexpected text"},
      {"(1.5) vcan0 0100102", "no ID#DATA"},
  };
  for (const auto& [line, reason] : cases) {
    const auto log = ParseCandump(good + good + line + "\n" + good, "run/candump.log");
    ASSERT_FALSE(log) << line;
    EXPECT_EQ(log.error.file, "run/candump.log:3") << line;
    EXPECT_NE(log.error.reason.find(reason), std::string::npos) << log.error.reason;
  }
  const auto cut = ParseCandump(good + "(1700000000.0002", "c.log");
  ASSERT_FALSE(cut);
  EXPECT_EQ(cut.error.file, "c.log:2");
  EXPECT_NE(cut.error.reason.find("cut record"), std::string::npos);
  const auto ok = ParseCandump(good + "\n(2.5) can0 12345678#00\n(3.0) vcan0 123##1AA\n", "o.log");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->frames.size(), 1u);
  EXPECT_EQ(ok->frames[0].time_ns, 1'700'000'000'000'100'000);
  EXPECT_EQ(ok->extended, 1u);
  EXPECT_EQ(ok->fd, 1u);
  EXPECT_EQ(ok->blank_lines, 1u);
  EXPECT_FALSE(ReadCandump("/nonexistent/candump.log"));
}

TEST(ReplayScenario, ScenarioJsonReadsBackAsTheControllerSide) {
  const config::Scenario s = Load(kExample2);
  const std::string json = plant::ScenarioJson(s).dump(2);
  const auto c = ControllerSideFromJson(json, "run/scenario.json");
  ASSERT_TRUE(c) << c.error.Message();
  EXPECT_EQ(c->name, "example2_spsd");
  // The same law: a record replays identical with either.
  const CandumpLog log = Parse(RecordLockstep(s, {}));
  EXPECT_EQ(ReplayAs(ScalarKind::kDouble, log, SetupFor(*c)).identical, 2000u);
  EXPECT_EQ(plant::ScenarioJson(config::Scenario{s.file, *c, s.plant}).dump(),
            plant::ScenarioJson(s).dump());
}

// A table reference: scenario.json names the CSV; the rows read back, and a
// record of the table run replays identical from the run's scenario.json.
TEST(ReplayScenario, TableScenarioJsonReadsItsRowsBack) {
  const config::Scenario s = Load(std::string(HIL_SOURCE_DIR) + "/scenarios/stimuli/table.toml");
  const host::Json j = plant::ScenarioJson(s);
  const auto c = ControllerSideFromJson(j.dump(2), "run/scenario.json");
  ASSERT_TRUE(c) << c.error.Message();
  ASSERT_TRUE(c->reference_table);
  EXPECT_EQ(c->reference.table.rows, s.controller.reference.table.rows);
  const CandumpLog log = Parse(RecordLockstep(s, {}));
  EXPECT_EQ(ReplayAs(ScalarKind::kDouble, log, SetupFor(*c)).identical, 2000u);
  host::Json bad = j;
  bad["reference"]["table_file"] = "/nonexistent/rows.csv";
  const auto missing = ControllerSideFromJson(bad.dump(), "s.json");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error.key, "reference.table_file");
}

TEST(ReplayScenario, BadScenarioJsonNamesTheKey) {
  const config::Scenario s = Load(kExample2);
  host::Json j = plant::ScenarioJson(s);
  auto expect = [](const host::Json& bad, const std::string& key, const std::string& reason) {
    const auto c = ControllerSideFromJson(bad.dump(), "s.json");
    ASSERT_FALSE(c) << key;
    EXPECT_EQ(c.error.file, "s.json");
    EXPECT_EQ(c.error.key, key);
    EXPECT_NE(c.error.Message().find(reason), std::string::npos) << c.error.Message();
  };
  host::Json bad = j;
  bad["controller"]["spsd"].erase("k1");
  expect(bad, "controller.spsd.k1", "missing");
  bad = j;
  bad["controller"]["spsd"]["k2"] = -1.0;
  expect(bad, "controller.spsd.k2", "out of range");
  bad = j;
  bad["controller"]["kind"] = "lqr";
  expect(bad, "controller.kind", "not one of");
  bad = j;
  bad["controller"]["spsd"]["k_a"] = {1.0, 2.0};
  expect(bad, "controller.spsd.k_a", "not an array of 4");
  bad = j;
  bad["run"]["control_rate_hz"] = nullptr;
  expect(bad, "run.control_rate_hz", "not a finite number");
  EXPECT_FALSE(ControllerSideFromJson("{ not json", "x.json"));
  EXPECT_FALSE(LoadReplayScenario("/nonexistent/scenario.json"));
}

}  // namespace
}  // namespace hil::replay
