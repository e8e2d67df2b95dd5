#include "firmware/platform/stm32/command_line.hpp"

#include <gtest/gtest.h>

namespace hil::stm32f4 {
namespace {

TEST(CommandLineTest, FindsValueOfKeyAmongWords) {
  const char* line = "hil-mcu-sil-float.elf duration=0.5 rows=0";
  double v = -1;
  ASSERT_TRUE(ParseDecimal(FindArgument(line, "duration"), v));
  EXPECT_DOUBLE_EQ(v, 0.5);
  ASSERT_TRUE(ParseDecimal(FindArgument(line, "rows"), v));
  EXPECT_DOUBLE_EQ(v, 0.0);
  EXPECT_EQ(FindArgument(line, "row"), nullptr);  // whole keys only
  EXPECT_EQ(FindArgument(line, "exit"), nullptr);
}

TEST(CommandLineTest, RejectsMalformedNumbers) {
  double v = 7;
  EXPECT_FALSE(ParseDecimal("", v));
  EXPECT_FALSE(ParseDecimal("1.2.3", v));
  EXPECT_FALSE(ParseDecimal("-1", v));
  EXPECT_FALSE(ParseDecimal(nullptr, v));
  EXPECT_DOUBLE_EQ(v, 7);
  EXPECT_TRUE(ParseDecimal("42", v));
  EXPECT_DOUBLE_EQ(v, 42);
}

}  // namespace
}  // namespace hil::stm32f4
