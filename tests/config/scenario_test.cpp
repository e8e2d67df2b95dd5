// Scenario files: the paper's three load with the values of docs/paper_notes.md;
// every kind of bad file gives an error naming the file, the dotted key and
// the reason; the controller-side loader never reads [plant]; hil-sim exits
// with 2 on a bad file and writes nothing.
#include "common/config/scenario.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

#ifndef HIL_SOURCE_DIR
#error "HIL_SOURCE_DIR must be defined by CMake"
#endif
#ifndef HIL_SIM_PATH
#error "HIL_SIM_PATH must be defined by CMake"
#endif

namespace hil::config {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

std::string PaperScenario(const std::string& name) {
  return std::string(HIL_SOURCE_DIR) + "/scenarios/paper/" + name + ".toml";
}

using hil::testing::ReadText;

class ScenarioFiles : public hil::testing::TempDirTest {
 protected:
  // Writes `text` to DIR/name.toml and returns its path.
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (fs::path(dir_) / (name + ".toml")).string();
    std::ofstream(path) << text;
    return path;
  }

  // Example 1 with the first occurrence of `from` replaced by `to` (which
  // must exist: the test is about that edit).
  std::string Edited(const std::string& name, const std::string& from, const std::string& to) {
    std::string text = ReadText(PaperScenario("example1"));
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << "edit anchor not found: " << from;
    if (pos != std::string::npos) text.replace(pos, from.size(), to);
    return Write(name, text);
  }

  // Loading `path` fails, and the message names the file, the key and the reason.
  void ExpectError(const std::string& path, const std::string& key, const std::string& reason) {
    const auto r = LoadScenario(path);
    ASSERT_FALSE(r) << "loaded although bad: " << path;
    const std::string msg = r.error.Message();
    EXPECT_EQ(r.error.file, path);
    EXPECT_EQ(r.error.key, key) << msg;
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    if (!key.empty()) {
      EXPECT_NE(msg.find(key + ":"), std::string::npos) << msg;
    }
    EXPECT_NE(msg.find(reason), std::string::npos) << msg;
  }
};

TEST(PaperScenarios, Example1LoadsWithPaperValues) {
  const auto r = LoadScenario(PaperScenario("example1"));
  ASSERT_TRUE(r) << r.error.Message();
  const Scenario& s = *r.value;
  const auto& p = s.plant.params;
  EXPECT_DOUBLE_EQ(p.inertia_kg_m2, 13e-4);
  EXPECT_DOUBLE_EQ(p.viscous_Nm_s_rad, 17e-4);
  EXPECT_DOUBLE_EQ(p.coulomb_Nm, 0.478);
  EXPECT_DOUBLE_EQ(p.beta_s_rad, 10.78e-4);
  EXPECT_EQ(p.alpha_Nm, 0.0);
  EXPECT_EQ(p.g.shape, model::RestoringShape::kNone);
  EXPECT_EQ(p.torque_limit_Nm, 9.5);
  EXPECT_EQ(s.plant.initial.position_rad, 0.0);
  EXPECT_EQ(s.plant.initial.velocity_rad_s, 0.0);

  const auto& c = s.controller;
  ASSERT_EQ(c.kind, control::ControllerKind::kSpsd);
  EXPECT_EQ(c.spsd.k1, 75.0);
  EXPECT_EQ(c.spsd.k2, 0.1);
  EXPECT_EQ(c.spsd.epsilon, 0.25);
  EXPECT_EQ(c.spsd.sigma1.shape, control::SaturationShape::kTanh);
  EXPECT_EQ(c.spsd.sigma1.bound, 5.0);
  EXPECT_EQ(c.spsd.sigma2.bound, 2.0);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(c.spsd.sigma_a[j].bound, 2.0);
  EXPECT_EQ(c.spsd.sigma_a[3].bound, 0.0);
  EXPECT_EQ(c.spsd.k_a, (control::Vec4<double>(20, 15, 20, 0)));
  EXPECT_EQ(c.spsd.phi0, control::Vec4<double>::Zero());
  EXPECT_DOUBLE_EQ(c.spsd.beta, 10.78e-4);
  EXPECT_EQ(c.spsd.g.shape, model::RestoringShape::kNone);
  EXPECT_EQ(c.reference.shape, model::ReferenceShape::kSinusoid);
  EXPECT_DOUBLE_EQ(c.reference.offset_rad, kPi / 4);
  EXPECT_DOUBLE_EQ(c.reference.amplitude_rad, 1.0);
  EXPECT_DOUBLE_EQ(c.reference.angular_frequency_rad_s, kPi / 4);

  const auto& f = s.plant.schedule;
  ASSERT_EQ(f.size(), 3U);
  EXPECT_EQ(f.delta_min(), 0.7);
  EXPECT_EQ(f.ValueAt(29.99), 1.0);
  EXPECT_EQ(f.ValueAt(30.0), 0.7);
  EXPECT_EQ(f.ValueAt(70.0), 1.0);
  EXPECT_EQ(c.run.control_rate_hz, 10000.0);
  EXPECT_EQ(c.run.duration_s, 100.0);
  EXPECT_EQ(c.run.command_latency_s, 0.0);
  EXPECT_EQ(c.name, "example1");
}

TEST(PaperScenarios, Example2SpsdLoadsWithPaperValues) {
  const auto r = LoadScenario(PaperScenario("example2_spsd"));
  ASSERT_TRUE(r) << r.error.Message();
  const auto& p = r.value->plant.params;
  EXPECT_NEAR(p.inertia_kg_m2, 0.55 * 0.3 * 0.3, 1e-12);
  EXPECT_EQ(p.viscous_Nm_s_rad, 0.093);
  EXPECT_EQ(p.coulomb_Nm, 0.01);
  EXPECT_EQ(p.beta_s_rad, 1.0);
  EXPECT_NEAR(p.alpha_Nm, 0.55 * 9.81 * 0.3, 1e-5);
  EXPECT_EQ(p.g.shape, model::RestoringShape::kSine);
  EXPECT_EQ(p.torque_limit_Nm, 12.0);
  const auto& c = r.value->controller;
  ASSERT_EQ(c.kind, control::ControllerKind::kSpsd);
  EXPECT_EQ(c.spsd.k1, 15.0);
  EXPECT_EQ(c.spsd.k2, 5.0);
  EXPECT_EQ(c.spsd.epsilon, 0.38);
  EXPECT_EQ(c.spsd.k_a, (control::Vec4<double>(6.5, 10, 8, 5)));
  for (int j = 0; j < 4; ++j) EXPECT_EQ(c.spsd.sigma_a[j].bound, 2.0);
  EXPECT_EQ(c.spsd.g.shape, model::RestoringShape::kSine);
  EXPECT_DOUBLE_EQ(c.reference.offset_rad, kPi / 2);
  EXPECT_DOUBLE_EQ(c.reference.angular_frequency_rad_s, 2 * kPi / 3);
  const auto& f = r.value->plant.schedule;
  ASSERT_EQ(f.size(), 4U);
  EXPECT_EQ(f.ValueAt(10.0), 0.5);
  EXPECT_EQ(f.ValueAt(30.0), 0.8);
  EXPECT_EQ(f.ValueAt(40.0), 1.0);
  EXPECT_EQ(c.run.control_rate_hz, 1000.0);
  EXPECT_EQ(c.run.duration_s, 60.0);
}

TEST(PaperScenarios, Example2Z00LoadsWithPaperValues) {
  const auto r = LoadScenario(PaperScenario("example2_z00"));
  ASSERT_TRUE(r) << r.error.Message();
  const auto& c = r.value->controller;
  ASSERT_EQ(c.kind, control::ControllerKind::kZ00);
  EXPECT_EQ(c.z00.k1, 30.0);
  EXPECT_EQ(c.z00.k2, 3.0);
  EXPECT_EQ(c.z00.k_a, 20.0);
  EXPECT_EQ(c.z00.epsilon, 0.5);
  EXPECT_EQ(c.z00.phi_max, 1.0);
  EXPECT_EQ(c.z00.phi0, 0.0);
  EXPECT_EQ(c.z00.beta, 1.0);
  EXPECT_EQ(r.value->plant.params.torque_limit_Nm, 12.0);
  EXPECT_EQ(c.run.control_rate_hz, 1000.0);
}

TEST_F(ScenarioFiles, SyntaxErrorNamesFileAndLine) {
  std::string text = ReadText(PaperScenario("example1"));
  const auto pos = text.find("k2 = 0.1");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 8, "k2 = = 0.1");
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
  ExpectError(Write("syntax", text), "", "line " + std::to_string(line));
  EXPECT_NE(LoadScenario(Write("syntax2", text)).error.reason.find("syntax"), std::string::npos);
}

TEST_F(ScenarioFiles, MissingRequiredKeyIsNamed) {
  ExpectError(Edited("missing_k1", "k1 = 75.0\n", ""), "controller.spsd.k1", "missing");
  ExpectError(Edited("missing_T", "torque_limit_Nm = 9.5", ""), "plant.torque_limit_Nm", "missing");
  ExpectError(Edited("missing_run", "[run]\nduration_s = 100.0", "[runs]\nduration_s = 100.0"),
              "run", "missing");
}

TEST_F(ScenarioFiles, NegativeGainIsRejected) {
  ExpectError(Edited("neg_k1", "k1 = 75.0", "k1 = -75.0"), "controller.spsd.k1", "must be > 0");
  ExpectError(Edited("neg_ka", "k_a = [20.0, 15.0", "k_a = [20.0, -15.0"), "controller.spsd.k_a",
              "must be >= 0");
  ExpectError(Edited("zero_eps", "epsilon = 0.25", "epsilon = 0.0"), "controller.spsd.epsilon",
              "must be > 0");
}

TEST_F(ScenarioFiles, UnknownKeyIsRejectedNotIgnored) {
  // phi0 is optional, so its misspelling would silently mean φ̂(0) = 0.
  ExpectError(Edited("typo_phi0", "k_a = [", "phi_0 = [0.0, 0.0, 0.0, 0.0]\nk_a = ["),
              "controller.spsd.phi_0", "unknown key");
  ExpectError(Edited("typo_run", "log_rate_hz = 1000.0", "log_rate = 1000.0"), "run.log_rate",
              "unknown key");
  ExpectError(Edited("typo_table", "[fault]", "[faults]"), "faults", "unknown key");
}

TEST_F(ScenarioFiles, WrongTypeIsRejected) {
  ExpectError(Edited("string_k1", "k1 = 75.0", "k1 = \"75\""), "controller.spsd.k1",
              "must be a number");
  ExpectError(Edited("table_sigma", "sigma1 = { shape = \"tanh\", bound = 5.0 }", "sigma1 = 5.0"),
              "controller.spsd.sigma1", "must be a table");
  ExpectError(Edited("bool_rate", "control_rate_hz = 10000.0", "control_rate_hz = true"),
              "run.control_rate_hz", "must be a number");
}

TEST_F(ScenarioFiles, BadEnumStringListsAllowedValues) {
  ExpectError(Edited("bad_kind", "kind = \"spsd\"", "kind = \"spds\""), "controller.kind",
              "unknown value \"spds\"");
  ExpectError(Edited("bad_shape", "sigma1 = { shape = \"tanh\"", "sigma1 = { shape = \"tahn\""),
              "controller.spsd.sigma1.shape", "expected one of: tanh, linear_tanh");
  ExpectError(Edited("bad_ref", "shape = \"sinusoid\"", "shape = \"sine\""), "reference.shape",
              "unknown value");
}

TEST_F(ScenarioFiles, ScheduleViolatingAssumption3NamesTheSegment) {
  ExpectError(Edited("delta_low", "{ t_s = 30.0, delta = 0.7 }", "{ t_s = 30.0, delta = 0.5 }"),
              "fault.schedule[1]", "outside [delta_min, 1]");
  ExpectError(Edited("dwell", "{ t_s = 70.0, delta = 1.0 }", "{ t_s = 30.5, delta = 1.0 }"),
              "fault.schedule[2]", "dwell");
  ExpectError(Edited("order", "{ t_s = 70.0, delta = 1.0 }", "{ t_s = 20.0, delta = 1.0 }"),
              "fault.schedule[2]", "strictly increasing");
  ExpectError(Edited("first", "{ t_s = 0.0, delta = 1.0 }", "{ t_s = 1.0, delta = 1.0 }"),
              "fault.schedule[0]", "t = 0");
  ExpectError(Edited("dmin", "delta_min = 0.7", "delta_min = 0.0"), "fault.delta_min", "(0, 1]");
}

TEST_F(ScenarioFiles, ControlRateOutOfRangeIsRejected) {
  ExpectError(Edited("fast", "control_rate_hz = 10000.0", "control_rate_hz = 2e6"),
              "run.control_rate_hz", "between 1 us and 50 ms");
  ExpectError(Edited("slow", "control_rate_hz = 10000.0", "control_rate_hz = 10.0"),
              "run.control_rate_hz", "between 1 us and 50 ms");
  ExpectError(Edited("zero", "control_rate_hz = 10000.0", "control_rate_hz = 0.0"),
              "run.control_rate_hz", "must be > 0");
}

TEST_F(ScenarioFiles, StrayTableForAnotherControllerIsRejected) {
  ExpectError(Edited("stray_z00", "[reference]",
                     "[controller.z00]\nk1 = 30.0\nk2 = 3.0\nk_a = 20.0\nepsilon = 0.5\n"
                     "phi_max = 1.0\n\n[reference]"),
              "controller.z00", "table present but controller.kind = \"spsd\"");
}

TEST_F(ScenarioFiles, MissingFileIsReported) {
  const std::string path = dir_ + "/nope.toml";
  const auto r = LoadScenario(path);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error.Message(), path + ": no such file");
  EXPECT_EQ(LoadControllerSide(path).error.Message(), path + ": no such file");
}

// An empty file and a directory would parse as an empty table; each gets its
// own message instead of "controller: missing table".
TEST_F(ScenarioFiles, EmptyFileIsReportedAsEmpty) {
  const std::string path = Write("empty", "");
  EXPECT_EQ(LoadScenario(path).error.Message(), path + ": the file is empty");
  EXPECT_EQ(LoadControllerSide(path).error.Message(), path + ": the file is empty");
  const std::string blank = Write("blank", "\n  # only a comment\n\n");
  EXPECT_EQ(LoadScenario(blank).error.Message(),
            blank + ": the file is empty (only comments or white space)");
}

// Non-ASCII outside comments and strings never reaches toml++ (Debian's
// 3.3.0 reaches __builtin_unreachable on U+00A1..U+0499 there; tests/fuzz
// found `a = [1, π]`); inside comments and strings it is fine.
TEST_F(ScenarioFiles, NonAsciiOutsideCommentsAndStringsIsRefusedBeforeParsing) {
  struct Case {
    const char* text;
    const char* where;
  };
  const Case cases[] = {
      {"a = [1, \u03c0]\n", "line 1, column 9"},      // a Greek letter in a bare value
      {"\u03c0 = 1\n", "line 1, column 1"},            // a bare key
      {"[run]\nx = 1 \u00b0\n", "line 2, column 7"},  // after a value
      {"a = \"x\\\"y\" # \u03c0\nb = {\u03b8 = 1}\n", "line 2, column 6"},  // escape, comment
      {"a = \"\"\"x\"\"\"\"\u03c0\n", "line 1, column 13"},  // a 4-quote close
      // A quote inside a bare value opens no string.
      {"mb_Nm = 0tttt::'\ufef8,", "line 1, column 17"},
      {"a = 1'\u03c0'\n", "line 1, column 7"},
      {"a = 3\"\".\"x\u03c0\"\n", "line 1, column 11"},  // '.' in a bare value
  };
  for (const Case& c : cases) {
    const std::string path = Write("nonascii", c.text);
    const auto r = LoadScenario(path);
    ASSERT_FALSE(r) << c.text;
    EXPECT_EQ(r.error.Message(), path + ": " + c.where +
                                     ": non-ASCII character outside a comment or a string "
                                     "(keys and values are ASCII)")
        << c.text;
    EXPECT_FALSE(LoadControllerSide(path)) << c.text;
  }
  // In a comment, a basic or a multi-line literal string it is only text:
  // the error is the next one (the missing [controller]), not the character.
  const std::string ok = Write("ascii_ok",
                               "# 2\u03c0 f\n[scenario]\nname = \"\u2264\u2014\" # \u00b0\n"
                               "description = '''\n\u2014\n'''\n");
  const std::string msg = LoadScenario(ok).error.Message();
  EXPECT_EQ(msg.find("non-ASCII"), std::string::npos) << msg;
  EXPECT_NE(msg.find("controller"), std::string::npos) << msg;
  // Strings where keys and values begin: in arrays over lines, inline
  // tables, dotted keys (the error is an unknown key, not the character).
  const std::string ok2 = Write("ascii_ok2",
                                "tags = [ \"\u2264\",\n  '\u2014' ]\nt = { \"k\u2264\" = 1 }\n"
                                "a.\"\u2264\" = 1\n");
  // After a line-ending backslash in a multi-line basic string toml++ asks about the next character as whitespace.
  const std::string trim = Write("nonascii_trim", "a = \"\"\"x \\  \n\n  \ufcff\"\"\"\n");
  EXPECT_EQ(LoadScenario(trim).error.Message(),
            trim + ": line 3, column 3: non-ASCII character right after a line-ending "
                   "backslash (not readable here)");
  const std::string esc = Write("nonascii_esc", "a = \"x\\\ufcff\"\n");
  EXPECT_EQ(LoadScenario(esc).error.Message(),
            esc + ": line 1, column 7: non-ASCII character after a backslash (no such escape)");
  const std::string msg2 = LoadScenario(ok2).error.Message();
  EXPECT_EQ(msg2.find("non-ASCII"), std::string::npos) << msg2;
  EXPECT_FALSE(msg2.empty());
}

TEST_F(ScenarioFiles, DirectoryIsReportedAsDirectory) {
  const std::string path = dir_ + "/scenarios.toml";
  ASSERT_TRUE(fs::create_directory(path));
  EXPECT_EQ(LoadScenario(path).error.Message(), path + ": is a directory, not a scenario file");
  EXPECT_EQ(LoadControllerSide(dir_).error.Message(),
            dir_ + ": is a directory, not a scenario file");
}

TEST_F(ScenarioFiles, UnreadableFileIsReported) {
  if (geteuid() == 0) GTEST_SKIP() << "root reads any file";
  const std::string path = Write("unreadable", ReadText(PaperScenario("example1")));
  fs::permissions(path, fs::perms::none);
  ExpectError(path, "", "cannot be read: Permission denied");
}

// The first error is the one reported, however many follow from it, and
// every way a lookup can fail midway leaves the rest of the load harmless.
TEST_F(ScenarioFiles, FirstErrorOfManyIsReported) {
  std::string text = ReadText(PaperScenario("example1"));
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"k1 = 75.0", "k1 = -1"},
                                 {"k2 = 0.1", "k2 = -1"},
                                 {"torque_limit_Nm = 9.5", "torque_limit_Nm = -1"}}) {
    text.replace(text.find(from), from.size(), to);
  }
  ExpectError(Write("many", text), "controller.spsd.k1", "must be > 0");
}

// One edit of Example 1 and the error it must give.
struct EditCase {
  const char* name;
  const char* from;
  const char* to;
  const char* key;
  const char* reason;
};

const EditCase kMalformedCases[] = {
    {"sigma_a_3", "  { shape = \"tanh\", bound = 0.0 },", "", "controller.spsd.sigma_a",
     "must have 4 entries"},
    {"sigma_a_num", "  { shape = \"tanh\", bound = 0.0 },", "  0.0,", "controller.spsd.sigma_a[3]",
     "must be a table"},
    {"sigma_a_absent", "sigma_a = [", "unused = [", "controller.spsd.sigma_a",
     "missing (required)"},
    {"sigma_a_scalar", "sigma_a = [", "sigma_a = 2.0\nunused = [", "controller.spsd.sigma_a",
     "must be an array"},
    {"k_a_3", "k_a = [20.0, 15.0, 20.0, 0.0]", "k_a = [20.0, 15.0, 20.0]", "controller.spsd.k_a",
     "must have 4 entries (got 3)"},
    {"k_a_scalar", "k_a = [20.0, 15.0, 20.0, 0.0]", "k_a = 20.0", "controller.spsd.k_a",
     "must be an array of 4 numbers"},
    {"k_a_str", "k_a = [20.0, 15.0", "k_a = [20.0, \"15\"", "controller.spsd.k_a[1]",
     "must be a number"},
    {"schedule_num", "{ t_s = 30.0, delta = 0.7 }", "0.7", "fault.schedule[1]",
     "must be a table {t_s, delta}"},
    {"schedule_empty", "schedule = [", "schedule = []\nunused = [", "fault.schedule", "missing"},
    {"kind_num", "kind = \"spsd\"", "kind = 1", "controller.kind", "must be a string"},
    {"inf", "k1 = 75.0", "k1 = inf", "controller.spsd.k1", "must be finite"},
    {"name_num", "name = \"example1\"", "name = 1", "scenario.name", "must be a string"},
    {"node_frac", "log_rate_hz = 1000.0", "log_rate_hz = 1000.0\nnode_id = 1.5", "run.node_id",
     "must be an integer in 0..15"},
    {"node_big", "log_rate_hz = 1000.0", "log_rate_hz = 1000.0\nnode_id = 1e300", "run.node_id",
     "must be an integer in 0..15"},
    {"knee", "sigma1 = { shape = \"tanh\", bound = 5.0 }",
     "sigma1 = { shape = \"linear_tanh\", bound = 5.0, knee = 1.5 }", "controller.spsd.sigma1.knee",
     "must be in (0, 1)"},
};

TEST_F(ScenarioFiles, MalformedArraysTablesAndSettingsAreNamed) {
  for (const EditCase& c : kMalformedCases) {
    SCOPED_TRACE(c.name);
    ExpectError(Edited(c.name, c.from, c.to), c.key, c.reason);
  }
  std::string run_scalar = ReadText(PaperScenario("example1"));
  run_scalar.replace(run_scalar.find("[run]"), 5, "[runs]");
  ExpectError(Write("run_scalar", "run = 1\n" + run_scalar), "run", "must be a table");
}

TEST_F(ScenarioFiles, TooManyFaultSegmentsAreRejected) {
  std::string many = "schedule = [\n";
  for (int i = 0; i < 33; ++i) many += "{ t_s = " + std::to_string(2 * i) + ".0, delta = 1.0 },\n";
  std::string text = ReadText(PaperScenario("example1"));
  const auto begin = text.find("schedule = [");
  text.replace(begin, text.find("]\n", begin) + 2 - begin, many + "]\n");
  ExpectError(Write("segments", text), "fault.schedule", "more than 32 segments");
}

// [plant] replaced by garbage that is still valid TOML.
std::string GarbagePlant(std::string text) {
  const auto begin = text.find("[plant]");
  const auto end = text.find("[controller]");
  text.replace(begin, end - begin,
               "[plant]\ninertia_kg_m2 = \"heavy\"\nviscous_Nm_s_rad = -1\nno_such_key = [1, 2]\n"
               "[plant.nested]\nwhatever = true\n\n");
  return text;
}

TEST_F(ScenarioFiles, ControllerSideNeverReadsPlantTable) {
  const std::string path =
      Write("garbage_plant", GarbagePlant(ReadText(PaperScenario("example1"))));
  const auto c = LoadControllerSide(path);
  ASSERT_TRUE(c) << c.error.Message();
  EXPECT_EQ(c.value->spsd.k1, 75.0);
  EXPECT_EQ(c.value->run.control_rate_hz, 10000.0);
  // The full loader does read it, and says what is wrong.
  ExpectError(path, "plant.inertia_kg_m2", "must be a number");
}

TEST_F(ScenarioFiles, ControllerSideStillValidatesItsOwnTables) {
  const auto c = LoadControllerSide(Edited("neg_k2", "k2 = 0.1", "k2 = -0.1"));
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error.key, "controller.spsd.k2");
}

using hil::testing::RunCommand;

TEST_F(ScenarioFiles, HilSimExitsWithTwoOnBadFileAndWritesNothing) {
  const std::string bad = Edited("cli_bad", "k1 = 75.0", "k1 = -75.0");
  const std::string out_dir = dir_ + "/out_run";
  std::string output;
  const int rc = RunCommand(
      std::string("'") + HIL_SIM_PATH + "' '" + bad + "' --out '" + out_dir + "'", &output);
  EXPECT_EQ(rc, 2) << output;
  EXPECT_NE(output.find(bad), std::string::npos) << output;
  EXPECT_NE(output.find("controller.spsd.k1"), std::string::npos) << output;
  EXPECT_NE(output.find("must be > 0"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(out_dir)) << "hil-sim created " << out_dir;

  // Same for a sweep, and for the plant side of the file.
  const std::string bad_plant =
      Write("cli_bad_plant", GarbagePlant(ReadText(PaperScenario("example1"))));
  output.clear();
  EXPECT_EQ(RunCommand(std::string("'") + HIL_SIM_PATH + "' '" + bad_plant +
                           "' --sweep --rates 1000 --latencies 0 --out '" + out_dir + "'",
                       &output),
            2)
      << output;
  EXPECT_NE(output.find("plant.inertia_kg_m2"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(out_dir));
}

TEST_F(ScenarioFiles, HilSimExitsWithTwoOnMissingFile) {
  const std::string out_dir = dir_ + "/out_missing";
  std::string output;
  EXPECT_EQ(RunCommand(std::string("'") + HIL_SIM_PATH + "' '" + dir_ + "/absent.toml' --out '" +
                           out_dir + "'",
                       &output),
            2);
  EXPECT_NE(output.find("absent.toml"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(out_dir));
}

}  // namespace
}  // namespace hil::config

namespace hil::config {
namespace {

// [controller] latency_compensation: off by default, validated.
class CompensationConfig : public ScenarioFiles {
 protected:
  std::string WithKeys(const std::string& name, const std::string& keys) {
    return Edited(name, "[controller]\n", "[controller]\n" + keys);
  }
};

TEST_F(CompensationConfig, OffByDefaultAndReadWhenGiven) {
  const auto plain = LoadScenario(PaperScenario("example1"));
  ASSERT_TRUE(plain) << plain.error.Message();
  EXPECT_EQ(plain.value->controller.compensation, control::LatencyCompensation::kOff);
  const auto fixed = LoadScenario(WithKeys(
      "fixed", "latency_compensation = \"fixed\"\nlatency_compensation_s = 0.0007\n"));
  ASSERT_TRUE(fixed) << fixed.error.Message();
  EXPECT_EQ(fixed.value->controller.compensation, control::LatencyCompensation::kFixed);
  EXPECT_DOUBLE_EQ(fixed.value->controller.compensation_latency_s, 0.0007);
  const auto measured = LoadScenario(WithKeys("measured", "latency_compensation = \"measured\"\n"));
  ASSERT_TRUE(measured) << measured.error.Message();
  EXPECT_EQ(measured.value->controller.compensation, control::LatencyCompensation::kMeasured);
}

// The reference must stay within the position the State frame carries
// (±134.217727 rad): beyond it no run can track it.
TEST_F(ScenarioFiles, ReferenceBeyondTheStatesPositionRangeIsRefused) {
  ExpectError(Edited("huge_amplitude", "amplitude_rad = 1.0", "amplitude_rad = 1e300"),
              "reference.amplitude_rad", "the position the State frame carries");
  ExpectError(Edited("edge", "amplitude_rad = 1.0", "amplitude_rad = 133.5"),
              "reference.amplitude_rad", "amplitude_rad + |offset_rad| = 134.285");
  EXPECT_TRUE(LoadScenario(Edited("inside", "amplitude_rad = 1.0", "amplitude_rad = 133.4")));
  const std::string jerk =
      "shape = \"minimum_jerk\"\nstart_rad = 0.0\ngoal_rad = 200.0\n"
      "duration_s = 1.0\n";
  std::string text = ReadText(PaperScenario("example1"));
  const auto from = text.find("shape = \"sinusoid\"");
  const auto to = text.find("[fault]");
  ASSERT_NE(from, std::string::npos);
  text.replace(from, to - from, jerk + "\n");
  ExpectError(Write("far_goal", text), "reference.goal_rad", "200 rad must lie within");
}

TEST_F(ScenarioFiles, HilSimRefusesAnUntrackableReferenceWithExit2) {
  const std::string bad = Edited("huge", "amplitude_rad = 1.0", "amplitude_rad = 1e300");
  const std::string out_dir = (fs::path(dir_) / "out").string();
  std::string output;
  const int rc = RunCommand(
      std::string("'") + HIL_SIM_PATH + "' '" + bad + "' --out '" + out_dir + "'", &output);
  EXPECT_EQ(rc, 2) << output;
  EXPECT_NE(output.find("reference.amplitude_rad"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(fs::path(out_dir) / "metrics.json"));
}

TEST_F(CompensationConfig, BadValuesNameTheKey) {
  ExpectError(WithKeys("bogus", "latency_compensation = \"smith\"\n"),
              "controller.latency_compensation", "");
  ExpectError(WithKeys("fixed_no_l", "latency_compensation = \"fixed\"\n"),
              "controller.latency_compensation_s", "missing");
  ExpectError(WithKeys("too_long",
                       "latency_compensation = \"fixed\"\n"
                       "latency_compensation_s = 0.5\n"),
              "controller.latency_compensation_s", "must be in [0, 0.01]");
  ExpectError(WithKeys("l_but_off", "latency_compensation_s = 0.0007\n"),
              "controller.latency_compensation_s", "latency_compensation = \"off\"");
}

}  // namespace
}  // namespace hil::config
