#include "firmware/platform/stm32/text_buffer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace hil::stm32f4 {
namespace {

template <typename F>
std::string Format(F append) {
  TextBuffer<64> b;
  append(b);
  return b.c_str();
}

TEST(TextBufferTest, FormatsIntegersIncludingExtremes) {
  EXPECT_EQ(Format([](auto& b) { b.AppendInt(0); }), "0");
  EXPECT_EQ(Format([](auto& b) { b.AppendInt(-42); }), "-42");
  EXPECT_EQ(Format([](auto& b) { b.AppendInt(std::numeric_limits<std::int64_t>::min()); }),
            "-9223372036854775808");
  EXPECT_EQ(Format([](auto& b) { b.AppendUnsigned(std::numeric_limits<std::uint64_t>::max()); }),
            "18446744073709551615");
  EXPECT_EQ(Format([](auto& b) { b.AppendHex(0xE000ED28U); }), "0xe000ed28");
}

TEST(TextBufferTest, FormatsFixedDecimalsWithRounding) {
  EXPECT_EQ(Format([](auto& b) { b.AppendFixed(-0.7853981634, 6); }), "-0.785398");
  EXPECT_EQ(Format([](auto& b) { b.AppendFixed(9.9999996, 6); }), "10.000000");
  EXPECT_EQ(Format([](auto& b) { b.AppendFixed(3.5, 0); }), "4");
  EXPECT_EQ(Format([](auto& b) { b.AppendFixed(12.25, 1); }), "12.3");  // half away from zero
  EXPECT_EQ(Format([](auto& b) { b.AppendFixed(-0.0, 2); }), "-0.00");
  EXPECT_EQ(Format([](auto& b) { b.AppendFixed(8.57, 9); }), "8.570000000");
}

TEST(TextBufferTest, FormatsScientificAcrossDecades) {
  EXPECT_EQ(Format([](auto& b) { b.AppendScientific(1.13e-4, 3); }), "1.13e-04");
  EXPECT_EQ(Format([](auto& b) { b.AppendScientific(-27.5, 3); }), "-2.75e+01");
  EXPECT_EQ(Format([](auto& b) { b.AppendScientific(9.9996, 4); }), "1.000e+01");
  EXPECT_EQ(Format([](auto& b) { b.AppendScientific(0.0, 2); }), "0.0e+00");
  EXPECT_EQ(Format([](auto& b) { b.AppendScientific(1e-300, 2); }), "1.0e-300");
  EXPECT_EQ(Format([](auto& b) { b.AppendScientific(1.7976931348623157e308, 3); }), "1.80e+308");
  EXPECT_EQ(Format([](auto& b) { b.AppendScientific(std::nan(""), 3); }), "nan");
  EXPECT_EQ(Format([](auto& b) { b.AppendFixed(-INFINITY, 3); }), "-inf");
}

TEST(TextBufferTest, DropsCharactersBeyondCapacityAndSaysSo) {
  TextBuffer<8> b;
  b.Append("0123456789");
  EXPECT_STREQ(b.c_str(), "0123456");
  EXPECT_TRUE(b.truncated());
  b.Clear();
  EXPECT_STREQ(b.c_str(), "");
  EXPECT_FALSE(b.truncated());
}

}  // namespace
}  // namespace hil::stm32f4
