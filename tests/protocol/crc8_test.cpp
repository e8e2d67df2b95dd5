// CRC-8 SAE J1850 against the check values of AUTOSAR_SWS_CRCLibrary (8-bit SAE J1850).
#include "common/protocol/crc8.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace hil::protocol {
namespace {

uint8_t CrcOf(const std::vector<uint8_t>& bytes) { return Crc8(bytes.data(), bytes.size()); }

TEST(Crc8Test, MatchesAutosarCheckValues) {
  EXPECT_EQ(CrcOf({0x00, 0x00, 0x00, 0x00}), 0x59);
  EXPECT_EQ(CrcOf({0xF2, 0x01, 0x83}), 0x37);
  EXPECT_EQ(CrcOf({0x0F, 0xAA, 0x00, 0x55}), 0x79);
  EXPECT_EQ(CrcOf({0x00, 0xFF, 0x55, 0x11}), 0xB8);
  EXPECT_EQ(CrcOf({0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}), 0xCB);
  EXPECT_EQ(CrcOf({0x92, 0x6B, 0x55}), 0x8C);
  EXPECT_EQ(CrcOf({0xFF, 0xFF, 0xFF, 0xFF}), 0x74);
}

TEST(Crc8Test, CheckStringGives4B) {
  const char text[] = "123456789";
  EXPECT_EQ(Crc8(reinterpret_cast<const uint8_t*>(text), 9), 0x4B);
}

TEST(Crc8Test, IsComputedAtCompileTime) {
  constexpr uint8_t kZeros[4] = {0, 0, 0, 0};
  static_assert(Crc8(kZeros, 4) == 0x59, "CRC-8 SAE J1850 of 00 00 00 00");
  SUCCEED();
}

TEST(Crc8Test, UpdateInPiecesEqualsOneBuffer) {
  const uint8_t all[] = {0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF};
  uint8_t reg = kCrc8Init;
  reg = Crc8Update(reg, all, 2);
  reg = Crc8Update(reg, all + 2, 7);
  EXPECT_EQ(Crc8Finish(reg), Crc8(all, sizeof all));
}

TEST(Crc8Test, EmptyInputGivesInitXorOut) { EXPECT_EQ(Crc8(nullptr, 0), 0x00); }

}  // namespace
}  // namespace hil::protocol
