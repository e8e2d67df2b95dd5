// ProcessMain: --help is 0, a bad argument or a flag combination the check
// refuses is 2 before anything loads, a load error is 2 with its message,
// and otherwise the run's exit code.
#include "common/host/process_main.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace hil::host {
namespace {

struct Args {
  std::string input;
  int code = 0;
  bool a = false, b = false;
};

void Define(CLI::App& app, Args& a) {
  app.add_option("input", a.input, "input")->required();
  app.add_option("--code", a.code, "the exit code Run returns");
  app.add_flag("--a", a.a, "a");
  app.add_flag("--b", a.b, "b");
}

std::string Check(const Args& a) { return a.a && a.b ? "--a and --b exclude each other" : ""; }

constexpr Program<Args> kProgram{"test-main", "a test program",
                                 "Exit codes: 0 ok, 2 bad input, 5 --code 5.", Define, Check};

int loads = 0, runs = 0;

Result<int> Load(const Args& a) {
  ++loads;
  if (a.input == "bad") return Result<int>::Fail({"bad", "key", "refused"});
  return Result<int>::Ok(static_cast<int>(a.input.size()));
}

ExitCode Run(const Args& a, int value) {
  ++runs;
  EXPECT_EQ(value, static_cast<int>(a.input.size()));
  return static_cast<ExitCode>(a.code);
}

int Main(std::vector<std::string> args) {
  args.insert(args.begin(), "test-main");
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  loads = runs = 0;
  return ProcessMain(kProgram, static_cast<int>(argv.size()), argv.data(), Load, Run);
}

TEST(ProcessMain, HelpIsZeroListsTheExitCodesAndLoadsNothing) {
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(Main({"--help"}), 0);
  const std::string help = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(help.find("Exit codes: 0 ok, 2 bad input, 5 --code 5."), std::string::npos) << help;
  EXPECT_EQ(loads, 0);
}

TEST(ProcessMain, BadArgumentsAndRefusedCombinationsAreTwoBeforeAnyLoad) {
  EXPECT_EQ(Main({}), ToInt(ExitCode::kBadInput));
  EXPECT_EQ(Main({"x", "--code", "nan"}), ToInt(ExitCode::kBadInput));
  EXPECT_EQ(Main({"x", "--a", "--b"}), ToInt(ExitCode::kBadInput));
  EXPECT_EQ(loads, 0);
}

TEST(ProcessMain, ALoadErrorIsTwoAndNamesFileKeyAndReason) {
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(Main({"bad"}), ToInt(ExitCode::kBadInput));
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err, "test-main: bad: key: refused\n");
  EXPECT_EQ(runs, 0);
}

TEST(ProcessMain, OtherwiseTheRunsExitCode) {
  EXPECT_EQ(Main({"abc"}), 0);
  EXPECT_EQ(runs, 1);
  EXPECT_EQ(Main({"abc", "--code", "5"}), ToInt(ExitCode::kRunFailed));
  EXPECT_EQ(runs, 1);
}

}  // namespace
}  // namespace hil::host
