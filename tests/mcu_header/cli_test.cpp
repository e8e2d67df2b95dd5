// hil-scenario-header as the MCU build runs it: exit 2 and the loader's
// message on a bad scenario, with nothing written (not even over an older
// header); exit 2 on bad arguments; a header written atomically, and left
// untouched when it would not change.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

#ifndef HIL_SCENARIO_HEADER_PATH
#error "HIL_SCENARIO_HEADER_PATH must be defined by CMake"
#endif
#ifndef HIL_SOURCE_DIR
#error "HIL_SOURCE_DIR must be defined by CMake"
#endif

namespace hil::testing {
namespace {

namespace fs = std::filesystem;

class ScenarioHeaderTool : public TempDirTest {
 protected:
  // Runs the tool with `args`; returns its exit status, output in *output.
  int Run(const std::string& args, std::string* output) {
    return RunCommand(std::string("'") + HIL_SCENARIO_HEADER_PATH + "' " + args, output);
  }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
};

const std::string kExample1 = std::string(HIL_SOURCE_DIR) + "/scenarios/paper/example1.toml";

TEST_F(ScenarioHeaderTool, BadScenarioExitsWithTwoAndWritesNothing) {
  std::string text = ReadText(kExample1);
  text.replace(text.find("k1 = 75.0"), 9, "k1 = -75.0");
  const std::string bad = Write("bad.toml", text);
  const std::string out = dir_ + "/sil_scenario.hpp";
  std::string output;
  EXPECT_EQ(Run("'" + bad + "' '" + out + "'", &output), 2) << output;
  EXPECT_NE(output.find(bad + ": controller.spsd.k1: must be > 0"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".tmp"));

  // An older header stays as it was.
  Write("sil_scenario.hpp", "// older");
  output.clear();
  EXPECT_EQ(Run("'" + bad + "' '" + out + "'", &output), 2) << output;
  EXPECT_EQ(ReadText(out), "// older");
}

// A table reference is rows of a CSV in the host's memory: refused, named.
TEST_F(ScenarioHeaderTool, TableReferenceIsRefusedAsHostOnly) {
  const std::string table = std::string(HIL_SOURCE_DIR) + "/scenarios/stimuli/table.toml";
  const std::string out = dir_ + "/sil_scenario.hpp";
  std::string output;
  EXPECT_EQ(Run("'" + table + "' '" + out + "'", &output), 2) << output;
  EXPECT_NE(output.find(table + ": reference.shape: \"table\" is host-only"), std::string::npos)
      << output;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(ScenarioHeaderTool, MissingEmptyOrDirectoryScenarioExitsWithTwo) {
  const std::string out = dir_ + "/sil_scenario.hpp";
  for (const auto& [path, reason] :
       {std::pair<std::string, std::string>{dir_ + "/absent.toml", "no such file"},
        {Write("empty.toml", ""), "the file is empty"},
        {dir_, "is a directory, not a scenario file"}}) {
    std::string output;
    EXPECT_EQ(Run("'" + path + "' '" + out + "'", &output), 2) << output;
    EXPECT_NE(output.find(path + ": " + reason), std::string::npos) << output;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST_F(ScenarioHeaderTool, WrongArgumentCountExitsWithTwoAndUsage) {
  std::string output;
  EXPECT_EQ(Run("'" + kExample1 + "'", &output), 2);
  EXPECT_NE(output.find("usage: hil-scenario-header SCENARIO.toml OUT.hpp"), std::string::npos)
      << output;
}

TEST_F(ScenarioHeaderTool, UnwritableOutputExitsWithOne) {
  std::string output;
  const std::string out = dir_ + "/no/such/dir/sil_scenario.hpp";
  EXPECT_EQ(Run("'" + kExample1 + "' '" + out + "'", &output), 1) << output;
  EXPECT_NE(output.find(out), std::string::npos) << output;
}

TEST_F(ScenarioHeaderTool, UnchangedHeaderIsNotRewritten) {
  const std::string out = dir_ + "/sil_scenario.hpp";
  std::string output;
  ASSERT_EQ(Run("'" + kExample1 + "' '" + out + "'", &output), 0) << output;
  const std::string first = ReadText(out);
  EXPECT_NE(first.find("inline constexpr char kName[] = \"example1\";"), std::string::npos);
  EXPECT_FALSE(fs::exists(out + ".tmp"));
  // Back-date it: an untouched file keeps the old time (no needless rebuild).
  const auto old_time = fs::last_write_time(out) - std::chrono::hours(1);
  fs::last_write_time(out, old_time);
  ASSERT_EQ(Run("'" + kExample1 + "' '" + out + "'", &output), 0) << output;
  EXPECT_EQ(fs::last_write_time(out), old_time);
  EXPECT_EQ(ReadText(out), first);
}

}  // namespace
}  // namespace hil::testing
