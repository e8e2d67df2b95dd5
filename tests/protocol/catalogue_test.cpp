// The message catalogue on its own (no codec included): ids, data ids and
// the field tables' layout.
#include "common/protocol/message_catalogue.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>

namespace hil::protocol {
namespace {

TEST(MessageIdTest, IdIsMessageIdShiftedByFourOrNode) {
  EXPECT_EQ(MakeCanId(MessageId::kState, 0), 0x010U);
  EXPECT_EQ(MakeCanId(MessageId::kCommand, 1), 0x021U);
  EXPECT_EQ(MakeCanId(MessageId::kFirmwareStatus, 15), 0x11FU);
  EXPECT_EQ(MessageIdOf(0x021), 0x02);
  EXPECT_EQ(NodeIdOf(0x021), 1);
  ASSERT_NE(FindMessage(0x10F), nullptr);
  EXPECT_STREQ(FindMessage(0x10F)->name, "PlantStatus");
  EXPECT_EQ(FindMessage(0x050), nullptr);
  EXPECT_EQ(FindMessage(0x810), nullptr);  // not an 11-bit id
}

TEST(MessageIdTest, IsKnownMessageAgreesWithFindMessageOnEveryId) {
  for (uint32_t id = 0; id <= 0x1000; ++id) {
    EXPECT_EQ(IsKnownMessage(id), FindMessage(id) != nullptr) << std::hex << id;
  }
}

TEST(MessageIdTest, ControlPathHasTheLowestIds) {
  for (const MessageInfo& info : kMessages) {
    if (info.id == MessageId::kState || info.id == MessageId::kCommand) continue;
    EXPECT_GT(MakeCanId(info.id, 0), MakeCanId(MessageId::kCommand, 15)) << info.name;
  }
}

TEST(MessageIdTest, DataIdsAreDistinct) {
  for (std::size_t i = 0; i < kMessages.size(); ++i) {
    for (std::size_t j = i + 1; j < kMessages.size(); ++j) {
      EXPECT_NE(kMessages[i].data_id, kMessages[j].data_id);
      EXPECT_NE(kMessages[i].id, kMessages[j].id);
    }
  }
}

TEST(FieldTableTest, FieldsAreInBitOrderWithoutOverlapInsideTheDlc) {
  for (const MessageInfo& info : kMessages) {
    ASSERT_GE(info.fields.size(), 2U) << info.name;
    EXPECT_STREQ(info.fields[0].name, "Crc") << info.name;
    EXPECT_STREQ(info.fields[1].name, "Counter") << info.name;
    unsigned next_free_bit = 0;
    for (const FieldInfo& field : info.fields) {
      EXPECT_GE(field.start, next_free_bit) << info.name << "." << field.name;
      EXPECT_GE(field.length, 1U) << info.name << "." << field.name;
      EXPECT_LE(field.length, 32U) << info.name << "." << field.name;
      next_free_bit = field.start + field.length;
      EXPECT_LE(next_free_bit, 8U * info.dlc) << info.name << "." << field.name;
      EXPECT_LE(field.raw_min, field.raw_max) << info.name << "." << field.name;
    }
  }
}

}  // namespace
}  // namespace hil::protocol
