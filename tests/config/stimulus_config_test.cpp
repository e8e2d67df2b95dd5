// The stimulus keys of a scenario: the [reference] shapes step, ramp,
// trapezoid, chirp and table (the CSV read and validated at load, errors
// naming its line) and the [fault.sensor] kinds bias/drift, noise and
// dropouts. Each value loads as written; each bad value is refused naming
// the file, the dotted key and the reason.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/config/reference_csv.hpp"
#include "common/config/scenario.hpp"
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
using hil::testing::ReadText;

// Example 2 with its [reference] replaced by `reference` (the body of the
// table) and `extra` appended.
std::string Example2With(const std::string& reference, const std::string& extra = "") {
  std::string text = ReadText(std::string(HIL_SOURCE_DIR) + "/scenarios/paper/example2_spsd.toml");
  const auto from = text.find("[reference]");
  const auto to = text.find("[fault]");
  EXPECT_NE(from, std::string::npos);
  EXPECT_NE(to, std::string::npos);
  text.replace(from, to - from, "[reference]\n" + reference + "\n\n");
  return text + "\n" + extra;
}

class StimulusConfig : public hil::testing::TempDirTest {
 protected:
  std::string WriteFile(const std::string& name, const std::string& text) {
    const std::string path = (fs::path(dir_) / name).string();
    std::ofstream(path) << text;
    return path;
  }
  Loaded<Scenario> Load(const std::string& text) { return LoadScenario(WriteFile("s.toml", text)); }
  // "ok", or the error's message.
  std::string ErrorOf(const std::string& text) {
    const Loaded<Scenario> l = Load(text);
    return l ? "ok" : l.error.Message();
  }
  void ExpectError(const std::string& text, const std::string& key, const std::string& reason) {
    const std::string e = ErrorOf(text);
    EXPECT_NE(e.find((fs::path(dir_) / "s.toml").string() + ": " + key + ": "), std::string::npos)
        << e;
    EXPECT_NE(e.find(reason), std::string::npos) << e;
  }
};

TEST_F(StimulusConfig, EveryAnalyticShapeLoadsAsWritten) {
  auto step =
      Load(Example2With("shape = \"step\"\nstart_rad = 0.1\nstep_rad = 0.5\nt_start_s = 2"));
  ASSERT_TRUE(step) << step.error.Message();
  EXPECT_EQ(step.value->controller.reference.shape, model::ReferenceShape::kStep);
  EXPECT_EQ(step.value->controller.reference.step_rad, 0.5);
  EXPECT_EQ(step.value->controller.reference.At(2.0).position_rad, 0.6);
  auto ramp = Load(Example2With(
      "shape = \"ramp\"\nstart_rad = 0\nrate_rad_s = -0.2\nt_start_s = 1\nt_end_s = 3"));
  ASSERT_TRUE(ramp) << ramp.error.Message();
  EXPECT_EQ(ramp.value->controller.reference.At(10.0).position_rad, -0.4);
  auto trap = Load(
      Example2With("shape = \"trapezoid\"\nstart_rad = 0\ngoal_rad = 1\nmax_velocity_rad_s = 0.5\n"
                   "max_acceleration_rad_s2 = 1"));
  ASSERT_TRUE(trap) << trap.error.Message();
  EXPECT_EQ(trap.value->controller.reference.At(100.0).position_rad, 1.0);
  auto chirp = Load(Example2With(
      "shape = \"chirp\"\namplitude_rad = 0.2\nf0_hz = 0.1\nf1_hz = 2\nduration_s = 5"));
  ASSERT_TRUE(chirp) << chirp.error.Message();
  EXPECT_EQ(chirp.value->controller.reference.f1_hz, 2.0);
  EXPECT_EQ(chirp.value->controller.reference.offset_rad, 0.0) << "default";
}

TEST_F(StimulusConfig, BadShapeKeysNameTheKeyAndTheRule) {
  ExpectError(Example2With("shape = \"step\"\nstart_rad = 0"), "reference.step_rad", "missing");
  ExpectError(Example2With("shape = \"step\"\nstart_rad = 0\nstep_rad = 1\ngoal_rad = 2"),
              "reference.goal_rad", "only meaningful for shape = \"minimum_jerk\", \"trapezoid\"");
  ExpectError(Example2With("shape = \"step\"\nstart_rad = 100\nstep_rad = 40"),
              "reference.step_rad", "start_rad + step_rad = 140 rad must lie within");
  ExpectError(Example2With("shape = \"ramp\"\nstart_rad = 0\nrate_rad_s = 1\nt_start_s = 3\n"
                           "t_end_s = 2"),
              "reference.t_end_s", "must be > t_start_s");
  ExpectError(Example2With("shape = \"ramp\"\nstart_rad = 0\nrate_rad_s = 100\nt_end_s = 2"),
              "reference.rate_rad_s", "must lie within");
  ExpectError(Example2With("shape = \"trapezoid\"\nstart_rad = 0\ngoal_rad = 1\n"
                           "max_velocity_rad_s = 0\nmax_acceleration_rad_s2 = 1"),
              "reference.max_velocity_rad_s", "must be > 0");
  ExpectError(Example2With("shape = \"chirp\"\namplitude_rad = 0.2\nf0_hz = 0.1\nf1_hz = 600\n"
                           "duration_s = 5"),
              "reference.f1_hz", "below half the control rate (500 Hz)");
  ExpectError(Example2With("shape = \"chirp\"\namplitude_rad = 0.2\nf0_hz = -1\nf1_hz = 1\n"
                           "duration_s = 5"),
              "reference.f0_hz", "must be >= 0");
  ExpectError(Example2With("shape = \"chirp\"\namplitude_rad = 0.2\nf0_hz = 1\nf1_hz = 1\n"
                           "phase_rad = 1\nduration_s = 5"),
              "reference.phase_rad", "only meaningful for shape = \"sinusoid\"");
  ExpectError(Example2With("shape = \"square\""), "reference.shape", "");
  ExpectError(Example2With("shape = \"sinusoid\"\namplitude_rad = 1\nfrequency_hz = 1\n"
                           "table_file = \"x.csv\""),
              "reference.table_file", "only meaningful for shape = \"table\"");
}

TEST_F(StimulusConfig, TableLoadsItsRowsRelativeToTheScenario) {
  WriteFile("rows.csv", "# a comment\nt_s,x_d_rad\n0,0\n0.05,0.1\n0.1,0.3\n\n0.15,0.3\n");
  auto l = Load(Example2With("shape = \"table\"\ntable_file = \"rows.csv\""));
  ASSERT_TRUE(l) << l.error.Message();
  const ControllerSide& c = l.value->controller;
  ASSERT_TRUE(c.reference_table);
  EXPECT_EQ(c.reference.table.rows, 4U);
  EXPECT_EQ(c.reference.table.time_s, c.reference_table->time_s.data());
  EXPECT_DOUBLE_EQ(c.reference.At(0.075).position_rad, 0.2);
  EXPECT_DOUBLE_EQ(c.reference_table->velocity_rad_s[1], 0.3 / 0.1);
  EXPECT_EQ(c.reference_table->velocity_rad_s[3], 0.0) << "at rest at the end";
  // A copy keeps the rows alive after the original is gone.
  Scenario copy;
  {
    Scenario original = *l.value;
    copy = original;
  }
  l.value.reset();
  EXPECT_DOUBLE_EQ(copy.controller.reference.At(0.075).position_rad, 0.2);
}

TEST_F(StimulusConfig, BadTablesNameTheCsvLine) {
  const std::string ref = "shape = \"table\"\ntable_file = \"rows.csv\"";
  const std::string csv = (fs::path(dir_) / "rows.csv").string();
  struct Case {
    const char* text;
    const char* reason;
  };
  for (const Case& c : {
           Case{"0,0\n0.05,0.1\n0.05,0.2\n", ":3: t_s = 0.05 is not after the previous row's"},
           Case{"0,0\n0.05,0.1\n0.01,0.2\n", ":3: t_s = 0.01 is not after"},
           Case{"0,0\n0.5,0.1\n", ":2: step of 0.5 s from the previous row exceeds"},
           Case{"0,0\n0.05\n", ":2: expected two comma-separated numbers"},
           Case{"0,0\n0.05,abc\n", ":2: x_d_rad is not a finite number"},
           Case{"0,0\n0.05,1,2\n", ":2: expected two"},
           Case{"-1,0\n0.05,1\n", ":1: t_s = -1 must be >= 0"},
           Case{"0,0\n0.05,nan\n", ":2: x_d_rad is not a finite number"},
           Case{"0,0\n0.05,500\n", ":2: x_d_rad = 500 beyond"},
           Case{"t_s,x_d_rad\n0,0\n", ": needs at least 2 rows"},
           Case{"time,position\n0,0\n0.05,1\n", ":1: t_s is not a finite number"},
       }) {
    WriteFile("rows.csv", c.text);
    ExpectError(Example2With(ref), "reference.table_file", csv + c.reason);
  }
  WriteFile("rows.csv", "0,0\n0.5,0.1\n");
  EXPECT_EQ(ErrorOf(Example2With(ref + "\ntable_max_step_s = 1")), "ok");
  ExpectError(Example2With(ref + "\ntable_max_step_s = 0"), "reference.table_max_step_s", "");
  ExpectError(Example2With("shape = \"table\"\ntable_file = \"absent.csv\""),
              "reference.table_file", "absent.csv: no such file");
  ExpectError(Example2With("shape = \"table\""), "reference.table_file", "missing");
  ExpectError(Example2With("shape = \"table\"\ntable_file = \".\""), "reference.table_file",
              "is a directory");
  const std::string fifo = (fs::path(dir_) / "fifo.csv").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ExpectError(Example2With("shape = \"table\"\ntable_file = \"fifo.csv\""), "reference.table_file",
              "fifo.csv: is not a regular file");
  ExpectError(Example2With("shape = \"table\"\ntable_file = 3"), "reference.table_file",
              "must be a string");
}

// hil-sim on a table whose CSV is bad: exit 2, the CSV's line named,
// nothing written.
TEST_F(StimulusConfig, HilSimRefusesABadTableWithExit2AndWritesNothing) {
  WriteFile("rows.csv", "0,0\n0.05,0.1\n0.04,0.2\n");
  const std::string scenario =
      WriteFile("s.toml", Example2With("shape = \"table\"\ntable_file = \"rows.csv\""));
  const std::string out = (fs::path(dir_) / "out").string();
  std::string output;
  const int rc = hil::testing::RunCommand(
      std::string("'") + HIL_SIM_PATH + "' '" + scenario + "' --out '" + out + "'", &output);
  EXPECT_EQ(rc, 2) << output;
  EXPECT_NE(output.find("reference.table_file: " + (fs::path(dir_) / "rows.csv").string() +
                        ":3: t_s = 0.04 is not after"),
            std::string::npos)
      << output;
  EXPECT_FALSE(fs::exists(fs::path(out) / "metrics.json"));
}

TEST_F(StimulusConfig, SensorFaultKeysLoadAndBadOnesAreNamed) {
  auto l = Load(Example2With("shape = \"step\"\nstart_rad = 0\nstep_rad = 0.5",
                             "[fault.sensor]\nbias_rad = 0.02\ndrift_rad_s = 0.001\n"
                             "noise_rad = 0.001\nnoise_shape = \"uniform\"\nseed = 9\n"
                             "dropout_share = 0.1\ndropout_periods = 3\ndropout_from_s = 2\n"
                             "dropout_s = 1\n"));
  ASSERT_TRUE(l) << l.error.Message();
  const model::SensorFaultConfig& f = l.value->plant.sensor;
  EXPECT_EQ(f.bias_rad, 0.02);
  EXPECT_EQ(f.noise_shape, model::NoiseShape::kUniform);
  EXPECT_EQ(f.seed, 9U);
  EXPECT_EQ(f.dropout_periods, 3U);
  EXPECT_EQ(f.bias_s, model::kWholeRunS) << "default: the whole run";
  EXPECT_TRUE(f.bias_active() && f.noise_active() && f.dropout_active());
  const std::string base = "shape = \"step\"\nstart_rad = 0\nstep_rad = 0.5";
  ExpectError(Example2With(base, "[fault.sensor]\nnoise_rad = -0.1"), "fault.sensor.noise_rad",
              "must be in [0, 100]");
  ExpectError(Example2With(base, "[fault.sensor]\nnoise_shape = \"pink\""),
              "fault.sensor.noise_shape", "");
  ExpectError(Example2With(base, "[fault.sensor]\ndropout_share = 2"), "fault.sensor.dropout_share",
              "must be in [0, 1]");
  ExpectError(Example2With(base, "[fault.sensor]\ndropout_periods = 0"),
              "fault.sensor.dropout_periods", "must be an integer");
  ExpectError(Example2With(base, "[fault.sensor]\ndropout_periods = 1.5"),
              "fault.sensor.dropout_periods", "must be an integer");
  ExpectError(Example2With(base, "[fault.sensor]\nseed = -1"), "fault.sensor.seed",
              "must be an integer");
  ExpectError(Example2With(base, "[fault.sensor]\nbias_rad = 1e9"), "fault.sensor.bias_rad",
              "must be in [-100, 100]");
  ExpectError(Example2With(base, "[fault.sensor]\ndrift_rad_s = inf"), "fault.sensor.drift_rad_s",
              "");
  ExpectError(Example2With(base, "[fault.sensor]\nbias_s = -1"), "fault.sensor.bias_s",
              "must be >= 0");
  ExpectError(Example2With(base, "[fault.sensor]\nnoise = 0.1"), "fault.sensor.noise", "");
}

// The firmware's loader reads the same rows (hil-firmware evaluates the
// reference itself); a text loaded under a name resolves against its folder.
TEST(ReferenceTableLoaders, ControllerSideAndTextLoadersReadTheRows) {
  const std::string file = std::string(HIL_SOURCE_DIR) + "/scenarios/stimuli/table.toml";
  const auto c = LoadControllerSide(file);
  ASSERT_TRUE(c) << c.error.Message();
  ASSERT_TRUE(c.value->reference_table);
  EXPECT_EQ(c.value->reference.table.rows, 201U);
  EXPECT_EQ(c.value->reference_table->file,
            fs::absolute(std::string(HIL_SOURCE_DIR) + "/scenarios/stimuli/table_move.csv")
                .lexically_normal()
                .string());
  const auto t = LoadScenarioText(ReadText(file), file);
  ASSERT_TRUE(t) << t.error.Message();
  EXPECT_EQ(t.value->controller.reference.At(2.0).position_rad,
            c.value->reference.At(2.0).position_rad);
  const auto elsewhere = LoadScenarioText(ReadText(file), "/nonexistent/dir/table.toml");
  ASSERT_FALSE(elsewhere);
  EXPECT_NE(elsewhere.error.Message().find("/nonexistent/dir/table_move.csv: no such file"),
            std::string::npos)
      << elsewhere.error.Message();
}

TEST(ReferenceCsv, ParsesSpacesCrlfAndAComment) {
  ReferenceTableData d;
  ASSERT_EQ(ParseReferenceCsv(" t_s , x_d_rad\r\n# c\r\n0 , 1\r\n0.01, 2\r\n0.02,3", "f.csv", 0.1,
                              10.0, &d),
            std::nullopt);
  ASSERT_EQ(d.time_s.size(), 3U);
  EXPECT_EQ(d.position_rad[2], 3.0);
  EXPECT_DOUBLE_EQ(d.velocity_rad_s[1], 100.0);
  EXPECT_EQ(d.View().rows, 3U);
}

}  // namespace
}  // namespace hil::config
