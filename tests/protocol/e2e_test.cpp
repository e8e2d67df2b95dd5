// E2E protection (CRC over the implicit data id, rolling counter) and the
// receiver-side counter checker.
#include "common/protocol/e2e.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>

namespace hil::protocol {
namespace {

CanFrame FrameWith(uint8_t dlc) {
  CanFrame frame;
  frame.id = 0x010;
  frame.dlc = dlc;
  for (uint8_t i = 0; i < 8; ++i) frame.data[i] = static_cast<uint8_t>(0x10 * i + 3);
  return frame;
}

TEST(E2eTest, CrcCoversDataIdLowByteFirstThenPayloadFromByte1) {
  CanFrame frame = FrameWith(4);
  const uint8_t covered[] = {0x01, 0xB1, frame.data[1], frame.data[2], frame.data[3]};
  EXPECT_EQ(E2eCrc(0xB101, frame), Crc8(covered, sizeof covered));
}

TEST(E2eTest, ProtectWritesCounterIntoLowNibbleOfByte1AndKeepsHighNibble) {
  CanFrame frame = FrameWith(8);
  frame.data[1] = 0xA0;
  E2eProtect(0x1234, 0x17, frame);  // counter taken mod 16
  EXPECT_EQ(frame.data[1], 0xA7);
  EXPECT_EQ(E2eCounterOf(frame), 7);
  EXPECT_TRUE(E2eCrcMatches(0x1234, frame));
}

TEST(E2eTest, SameBytesUnderAnotherDataIdFailTheCrc) {
  CanFrame frame = FrameWith(8);
  E2eProtect(0xB101, 3, frame);
  EXPECT_TRUE(E2eCrcMatches(0xB101, frame));
  EXPECT_FALSE(E2eCrcMatches(0xB102, frame));
  EXPECT_FALSE(E2eCrcMatches(0x01B1, frame));  // byte order of the data id matters
}

TEST(E2eTest, BytesPastTheDlcAreNotCovered) {
  CanFrame frame = FrameWith(4);
  E2eProtect(0xB103, 1, frame);
  frame.data[5] ^= 0xFF;
  EXPECT_TRUE(E2eCrcMatches(0xB103, frame));
}

TEST(E2eTest, FrameCrcFromItsBytesIsTheWordCrcAndTheBytewiseCrc) {
  std::mt19937 rng(8);
  for (int i = 0; i < 20000; ++i) {
    CanFrame f{};
    f.dlc = static_cast<uint8_t>(rng() % 9);
    for (auto& b : f.data) b = static_cast<uint8_t>(rng());
    const auto data_id = static_cast<uint16_t>(rng());
    const uint8_t id_bytes[2] = {static_cast<uint8_t>(data_id & 0xFFU),
                                 static_cast<uint8_t>(data_id >> 8)};
    uint8_t reg = Crc8Update(kCrc8Init, id_bytes, 2);
    if (f.dlc > 1) reg = Crc8Update(reg, &f.data[1], f.dlc - 1U);
    ASSERT_EQ(E2eCrc(data_id, f), Crc8Finish(reg)) << "dlc " << int{f.dlc};
    ASSERT_EQ(E2eCrc(data_id, f), E2eCrcOfWord(data_id, PayloadWord(f), f.dlc));
  }
}

TEST(E2eCheckerTest, FirstFrameIsOkWhateverItsCounter) {
  E2eChecker checker;
  EXPECT_EQ(checker.Check(DecodeStatus::kOk, 9), E2eResult::kOk);
  EXPECT_EQ(checker.last_counter(), 9);
}

TEST(E2eCheckerTest, CounterWrapsFrom15To0) {
  E2eChecker checker;
  for (int i = 0; i < 40; ++i) {
    EXPECT_EQ(checker.Check(DecodeStatus::kOk, static_cast<uint8_t>(i % 16)), E2eResult::kOk)
        << "frame " << i;
  }
  EXPECT_EQ(checker.counters().Of(E2eResult::kOk), 40U);
  EXPECT_EQ(checker.counters().Rejected(), 0U);
}

TEST(E2eCheckerTest, SameCounterIsRepeatedAndNotNewData) {
  E2eChecker checker;
  ASSERT_EQ(checker.Check(DecodeStatus::kOk, 4), E2eResult::kOk);
  const E2eResult again = checker.Check(DecodeStatus::kOk, 4);
  EXPECT_EQ(again, E2eResult::kRepeated);
  EXPECT_FALSE(IsNewData(again));
  EXPECT_FALSE(IsRejected(again));
  EXPECT_EQ(checker.Check(DecodeStatus::kOk, 5), E2eResult::kOk);
  EXPECT_EQ(checker.counters().Of(E2eResult::kRepeated), 1U);
}

TEST(E2eCheckerTest, SmallGapIsOkSomeLostAndCountsTheLostFrames) {
  E2eChecker checker(E2eChecker::Config{3});
  ASSERT_EQ(checker.Check(DecodeStatus::kOk, 14), E2eResult::kOk);
  EXPECT_EQ(checker.Check(DecodeStatus::kOk, 1), E2eResult::kOkSomeLost);  // 15, 0 lost
  EXPECT_EQ(checker.counters().lost_frames, 2U);
  EXPECT_TRUE(IsNewData(E2eResult::kOkSomeLost));
}

TEST(E2eCheckerTest, LargeJumpIsWrongSequenceThenResyncs) {
  E2eChecker checker(E2eChecker::Config{3});
  ASSERT_EQ(checker.Check(DecodeStatus::kOk, 0), E2eResult::kOk);
  const E2eResult jump = checker.Check(DecodeStatus::kOk, 8);
  EXPECT_EQ(jump, E2eResult::kWrongSequence);
  EXPECT_TRUE(IsRejected(jump));
  EXPECT_EQ(checker.Check(DecodeStatus::kOk, 9), E2eResult::kOk);
  EXPECT_EQ(checker.counters().Rejected(), 1U);
}

TEST(E2eCheckerTest, StrayOutOfSequenceFrameDoesNotMoveTheReference) {
  E2eChecker checker(E2eChecker::Config{3});
  ASSERT_EQ(checker.Check(DecodeStatus::kOk, 0), E2eResult::kOk);
  ASSERT_EQ(checker.Check(DecodeStatus::kOk, 1), E2eResult::kOk);
  EXPECT_EQ(checker.Check(DecodeStatus::kOk, 9), E2eResult::kWrongSequence);  // stray
  EXPECT_EQ(checker.Check(DecodeStatus::kOk, 2), E2eResult::kOk);  // the real stream goes on
  EXPECT_EQ(checker.Check(DecodeStatus::kOk, 3), E2eResult::kOk);
  EXPECT_EQ(checker.last_counter(), 3);
  EXPECT_EQ(checker.counters().Rejected(), 1U);
}

TEST(E2eCheckerTest, MaxDeltaOneAcceptsNoLoss) {
  E2eChecker checker(E2eChecker::Config{1});
  ASSERT_EQ(checker.Check(DecodeStatus::kOk, 0), E2eResult::kOk);
  EXPECT_EQ(checker.Check(DecodeStatus::kOk, 2), E2eResult::kWrongSequence);
}

TEST(E2eCheckerTest, DecodeFailuresAreCountedAndLeaveTheCounterAlone) {
  E2eChecker checker;
  ASSERT_EQ(checker.Check(DecodeStatus::kOk, 3), E2eResult::kOk);
  EXPECT_EQ(checker.Check(DecodeStatus::kBadCrc, 4), E2eResult::kBadCrc);
  EXPECT_EQ(checker.Check(DecodeStatus::kBadLength, 4), E2eResult::kBadLength);
  EXPECT_EQ(checker.Check(DecodeStatus::kUnknownId, 4), E2eResult::kUnknownId);
  EXPECT_EQ(checker.Check(DecodeStatus::kOutOfRange, 4), E2eResult::kOutOfRange);
  EXPECT_EQ(checker.last_counter(), 3);
  EXPECT_EQ(checker.Check(DecodeStatus::kOk, 4), E2eResult::kOk);
  const E2eCounters& c = checker.counters();
  EXPECT_EQ(c.Of(E2eResult::kBadCrc), 1U);
  EXPECT_EQ(c.Of(E2eResult::kBadLength), 1U);
  EXPECT_EQ(c.Of(E2eResult::kUnknownId), 1U);
  EXPECT_EQ(c.Of(E2eResult::kOutOfRange), 1U);
  EXPECT_EQ(c.Rejected(), 4U);
  EXPECT_EQ(c.Of(E2eResult::kOk), 2U);
}

TEST(E2eCheckerTest, ResetAcceptsAnyCounterNextAndKeepsCounts) {
  E2eChecker checker;
  ASSERT_EQ(checker.Check(DecodeStatus::kOk, 3), E2eResult::kOk);
  checker.Reset();
  EXPECT_EQ(checker.Check(DecodeStatus::kOk, 11), E2eResult::kOk);
  EXPECT_EQ(checker.counters().Of(E2eResult::kOk), 2U);
}

TEST(E2eCheckerTest, ResultsHaveNames) {
  EXPECT_STREQ(ToString(E2eResult::kWrongSequence), "wrong_sequence");
  EXPECT_STREQ(ToString(DecodeStatus::kBadCrc), "bad_crc");
}

}  // namespace
}  // namespace hil::protocol
