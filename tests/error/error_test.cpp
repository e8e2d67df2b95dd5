// host::Error, Result<T> and Status; config::ConfigError and Loaded<T> are
// that type (a loader's error is a host::Error with the same message).
#include "common/error/error.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <type_traits>

#include "common/config/scenario.hpp"

namespace hil::host {
namespace {

TEST(Error, MessageNamesFileKeyAndReasonLeavingEmptyPartsOut) {
  EXPECT_EQ((Error{"a.toml", "run.duration_s", "must be > 0"}).Message(),
            "a.toml: run.duration_s: must be > 0");
  EXPECT_EQ((Error{"a.toml", "", "the file is empty"}).Message(), "a.toml: the file is empty");
  EXPECT_EQ((Error{"", "", "no such interface"}).Message(), "no such interface");
}

TEST(Result, HoldsAValueOrTheErrorThatKeptItFromBeingMade) {
  const Result<int> ok = Result<int>::Ok(7);
  ASSERT_TRUE(ok);
  EXPECT_EQ(*ok, 7);
  const Result<std::unique_ptr<int>> moved =
      Result<std::unique_ptr<int>>::Ok(std::make_unique<int>(3));
  ASSERT_TRUE(moved);
  EXPECT_EQ(**moved, 3);
  const Result<int> bad = Result<int>::Fail({"f", "k", "r"});
  EXPECT_FALSE(bad);
  EXPECT_EQ(bad.error.Message(), "f: k: r");
}

TEST(Status, IsSuccessByDefaultAndCarriesTheFirstError) {
  Status s;
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(s.Message(), "");
  s = Status::Fail("out/log.csv", "No space left on device");
  EXPECT_FALSE(s);
  EXPECT_EQ(s.error().file, "out/log.csv");
  EXPECT_EQ(s.Message(), "out/log.csv: No space left on device");
}

TEST(ConfigError, IsTheHostErrorWithTheSameMessage) {
  static_assert(std::is_base_of_v<Error, config::ConfigError>);
  static_assert(std::is_same_v<config::Loaded<int>, Result<int, config::ConfigError>>);
  const config::Loaded<config::Scenario> loaded =
      config::LoadScenarioText("[run]\nduration_s = -1\n", "x.toml");
  ASSERT_FALSE(loaded);
  const Error& as_host = loaded.error;
  EXPECT_EQ(as_host.file, "x.toml");
  EXPECT_FALSE(as_host.reason.empty());
  EXPECT_EQ(as_host.Message(), loaded.error.Message());
}

}  // namespace
}  // namespace hil::host
