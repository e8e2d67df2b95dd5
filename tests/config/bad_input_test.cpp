// Bad input, table-driven: every scenario field and command-line override
// that once hung, aborted (bad_alloc, UBSan) or exited 0 with a meaningless
// run, for hil-sim, hil-plant and hil-firmware. Each case must exit 2 within
// a second, with a message naming the file, the key (or flag) and the reason,
// and write nothing. The bus programs validate before they open the bus, so
// these run without vcan0.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

#if !defined(HIL_SOURCE_DIR) || !defined(HIL_SIM_PATH) || !defined(HIL_PLANT_PATH) || \
    !defined(HIL_FIRMWARE_PATH)
#error "HIL_SOURCE_DIR, HIL_SIM_PATH, HIL_PLANT_PATH and HIL_FIRMWARE_PATH must be defined"
#endif

namespace {

namespace fs = std::filesystem;
using hil::testing::ReadText;
using hil::testing::RunCommand;

enum class Program { kSim, kPlant, kFirmware };

struct BadCase {
  const char* name;
  Program program;
  const char* from;    // edit of Example 2 SP-SD ("" = none)
  const char* to;
  const char* args;    // extra command-line arguments
  const char* key;     // must appear in the message ("" = the file alone)
  const char* reason;  // must appear in the message
};

// The file special cases: "@empty" (0 bytes), "@dir" (a directory),
// "@repro" (tests/data/toml_unreachable.toml: toml++ reaches unreachable).
const BadCase kCases[] = {
    {"SubstepTiny_Hung", Program::kSim, "max_substep_s = 2.5e-4", "max_substep_s = 1e-10", "",
     "run.max_substep_s", "must be in [period / "},
    {"SubstepDenormal_UBSanFloatToInt", Program::kSim, "max_substep_s = 2.5e-4",
     "max_substep_s = 1e-300", "", "run.max_substep_s", "must be in"},
    {"SubstepTiny_Plant", Program::kPlant, "max_substep_s = 2.5e-4", "max_substep_s = 1e-10", "",
     "run.max_substep_s", "must be in"},
    {"RateInf_Hung", Program::kSim, "", "", "--rate inf", "--rate", "not a finite number"},
    {"DurationHuge_BadAlloc", Program::kSim, "duration_s = 60.0", "duration_s = 1e12", "",
     "run.duration_s", "what the record holds"},
    {"DurationHuge_BadAlloc_Plant", Program::kPlant, "duration_s = 60.0", "duration_s = 1e12", "",
     "run.duration_s", "what the record holds"},
    {"DurationHuge_BadAlloc_Firmware", Program::kFirmware, "duration_s = 60.0",
     "duration_s = 1e12", "", "run.duration_s", "what the record holds"},
    {"DurationFlagInf_BadAlloc", Program::kSim, "", "", "--duration inf", "--duration",
     "not a finite number"},
    {"DurationFlagBeyondRecord", Program::kSim, "", "", "--duration 99999",
     "--duration (overrides run.duration_s)", "what the record holds"},
    {"DurationFlagBeyondRecord_Plant", Program::kPlant, "", "", "--duration 99999",
     "--duration (overrides run.duration_s)", "what the record holds"},
    {"DurationTiny_EmptyLog", Program::kSim, "duration_s = 60.0", "duration_s = 1e-9", "",
     "run.duration_s", "at least 10 control periods"},
    {"DurationFlagTiny", Program::kSim, "", "", "--duration 0.002",
     "--duration (overrides run.duration_s)", "at least 10 control periods"},
    {"RateFlagTooSlow_BypassedLimit", Program::kSim, "", "", "--rate 10",
     "--rate (overrides run.control_rate_hz)", "between 1 us and 50 ms"},
    {"RateFlagTooSlow_Plant", Program::kPlant, "", "", "--rate 10",
     "--rate (overrides run.control_rate_hz)", "between 1 us and 50 ms"},
    {"RateFlagTooSlow_Firmware", Program::kFirmware, "", "", "--rate 10",
     "--rate (overrides run.control_rate_hz)", "between 1 us and 50 ms"},
    {"LatencyFlag_BypassedLimit", Program::kSim, "", "", "--latency 5", "--latency", ""},
    {"LatencyFlagAboveScenarioLimit", Program::kSim, "", "", "--latency 0.5",
     "--latency (overrides run.command_latency_s)", "must be in [0, 0.1]"},
    {"LatencyFlagAboveScenarioLimit_Plant", Program::kPlant, "", "", "--latency 0.5",
     "--latency (overrides run.command_latency_s)", "must be in [0, 0.1]"},
    {"LogRateFlag_BypassedLimit", Program::kSim, "", "", "--log-rate 1e9", "--log-rate", ""},
    {"LogRateFlagAboveControlRate", Program::kSim, "", "", "--log-rate 5000",
     "--log-rate (overrides run.log_rate_hz)", "not exceed the control rate"},
    {"InertiaDenormal_NaN", Program::kSim, "inertia_kg_m2 = 0.0495", "inertia_kg_m2 = 1e-300", "",
     "plant.inertia_kg_m2", "must be in ["},
    {"InertiaDenormal_Plant", Program::kPlant, "inertia_kg_m2 = 0.0495",
     "inertia_kg_m2 = 1e-300", "", "plant.inertia_kg_m2", "must be in ["},
    {"StiffPlantForTheSubstep", Program::kSim, "inertia_kg_m2 = 0.0495", "inertia_kg_m2 = 1e-5",
     "", "run.max_substep_s", "the integration diverges"},
    {"EmptyFile", Program::kSim, "@empty", "", "", "", "the file is empty"},
    {"EmptyFile_Firmware", Program::kFirmware, "@empty", "", "", "", "the file is empty"},
    {"Directory", Program::kSim, "@dir", "", "", "", "is a directory"},
    {"Directory_Plant", Program::kPlant, "@dir", "", "", "", "is a directory"},
    {"TomlUnreachableReproducer", Program::kSim, "@repro", "", "", "",
     "line 6, column 15: non-ASCII character outside a comment or a string"},
    {"NulByte", Program::kSim, "@nul", "", "", "", "NUL byte"},
    {"NulByte_Firmware", Program::kFirmware, "@nul", "", "", "", "NUL byte"},
    {"ControlCharacter", Program::kSim, "@ctrl", "", "", "", "control character 0x07"},
};

class BadInput : public hil::testing::TempDirTest,
                 public ::testing::WithParamInterface<BadCase> {
 protected:
  std::string Scenario(const BadCase& c) {
    const std::string base = std::string(HIL_SOURCE_DIR) + "/scenarios/paper/example2_spsd.toml";
    const std::string path = dir_ + "/" + c.name + ".toml";
    const std::string from = c.from;
    if (from == "@dir") {
      fs::create_directory(path);
      return path;
    }
    if (from == "@repro") return std::string(HIL_SOURCE_DIR) + "/tests/data/toml_unreachable.toml";
    std::string text = from == "@empty" ? "" : ReadText(base);
    if (from == "@nul") text.insert(text.find("[plant]"), std::string("#\0x\n", 4));
    if (from == "@ctrl") text.insert(text.find("[plant]"), "# bell \a\n");
    if (!from.empty() && from[0] != '@') {
      const auto pos = text.find(from);
      EXPECT_NE(pos, std::string::npos) << "edit anchor not found: " << from;
      if (pos != std::string::npos) text.replace(pos, from.size(), c.to);
    }
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
};

TEST_P(BadInput, ExitsTwoWithFileKeyAndReasonWritesNothingWithinASecond) {
  const BadCase& c = GetParam();
  const std::string file = Scenario(c);
  const std::string out = dir_ + "/out";
  std::string cmd;
  switch (c.program) {
    case Program::kSim: cmd = std::string("'") + HIL_SIM_PATH + "' '" + file + "' --quiet"; break;
    case Program::kPlant:
      cmd = std::string("'") + HIL_PLANT_PATH + "' '" + file + "' --quiet --iface hil_absent0";
      break;
    case Program::kFirmware:
      cmd = std::string("'") + HIL_FIRMWARE_PATH + "' '" + file + "' --quiet --iface hil_absent0";
      break;
  }
  cmd += " --out '" + out + "' " + c.args;
  std::string output;
  const auto t0 = std::chrono::steady_clock::now();
  // timeout: a case that hangs fails here (124) instead of hanging the suite.
  const int rc = RunCommand("timeout 10 " + cmd, &output);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rc, 2) << cmd << "\n" << output;
  // The message names the file (CLI11's own range errors name the flag only:
  // they are found before the file is read).
  if (std::string(c.args).empty()) {
    EXPECT_NE(output.find(file), std::string::npos) << output;
  }
  EXPECT_NE(output.find(c.key), std::string::npos) << "key " << c.key << "\n" << output;
  EXPECT_NE(output.find(c.reason), std::string::npos) << "reason " << c.reason << "\n" << output;
  EXPECT_EQ(output.find("Sanitizer"), std::string::npos) << output;
  EXPECT_EQ(output.find("runtime error"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(out)) << "wrote " << out;
  EXPECT_LT(wall_s, 1.0) << cmd;
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInput, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<BadCase>& i) {
                           return std::string(i.param.name);
                         });

// The flags reach exactly the scenario's limits: a value at the limit runs.
TEST(BadInputLimits, FlagsAtTheScenarioLimitsAreAccepted) {
  const std::string base = std::string(HIL_SOURCE_DIR) + "/scenarios/paper/example2_spsd.toml";
  const std::string out =
      (fs::temp_directory_path() / ("hil_limits_" + std::to_string(::getpid()))).string();
  std::string output;
  const int rc = RunCommand(std::string("'") + HIL_SIM_PATH + "' '" + base + "' --quiet --out '" +
                                out + "' --rate 20 --latency 0.1 --duration 0.5 --log-rate 20",
                            &output);
  EXPECT_EQ(rc, 0) << output;
  EXPECT_TRUE(fs::exists(out + "/log.csv"));
  std::error_code ec;
  fs::remove_all(out, ec);
}

}  // namespace
