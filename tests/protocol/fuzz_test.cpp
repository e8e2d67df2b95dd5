// Random and mutated frames never crash a decoder and never decode as OK
// unless the id, length and CRC are all right.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include "common/protocol/messages.hpp"

namespace hil::protocol {
namespace {

/// Decodes frame as every message; returns how many decoders said kOk and
/// checks each kOk is backed by a matching id, DLC and CRC.
template <typename Msg>
int DecodeAs(const CanFrame& frame) {
  Msg msg{};
  if (Decode(frame, msg) != DecodeStatus::kOk) return 0;
  const MessageInfo* info = FindMessage(frame.id);
  EXPECT_NE(info, nullptr);
  if (info == nullptr) return 1;
  EXPECT_EQ(frame.dlc, info->dlc);
  EXPECT_TRUE(E2eCrcMatches(info->data_id, frame));
  return 1;
}

int DecodeAsEverything(const CanFrame& frame) {
  return DecodeAs<StateMsg>(frame) + DecodeAs<CommandMsg>(frame) + DecodeAs<FaultInjectMsg>(frame) +
         DecodeAs<RunControlMsg>(frame) + DecodeAs<PlantStatusMsg>(frame) +
         DecodeAs<FirmwareStatusMsg>(frame);
}

TEST(ProtocolFuzzTest, RandomFramesNeverDecodeOkWithoutAMatchingCrc) {
  std::mt19937_64 rng(7);
  int ok = 0;
  for (int i = 0; i < 300000; ++i) {
    CanFrame frame;
    // Mostly our ids (so the CRC check is what decides), some anything.
    frame.id = (i % 4 == 0) ? static_cast<uint32_t>(rng() & 0x1FFFFFFF)
                            : static_cast<uint32_t>((rng() % 0x12) << 4 | (rng() & 0xF));
    frame.dlc = static_cast<uint8_t>((i % 3 == 0) ? rng() % 256 : (rng() % 2 ? 8 : 4));
    for (auto& b : frame.data) b = static_cast<uint8_t>(rng());
    const int n = DecodeAsEverything(frame);
    EXPECT_LE(n, 1);
    ok += n;
  }
  // About 1 in 256 random frames with a right id and DLC has a right CRC
  // (about half of those then fail the range checks; ~45 expected): the
  // check above is exercised.
  EXPECT_GT(ok, 15);
}

TEST(ProtocolFuzzTest, EverySingleBitFlipOfAGoodFrameIsRejected) {
  std::mt19937_64 rng(8);
  for (int round = 0; round < 50; ++round) {
    CanFrame frames[6];
    ASSERT_EQ(Encode(StateMsg{1.25 * round, -3.5, static_cast<uint8_t>(round)}, 0, frames[0]),
              EncodeStatus::kOk);
    ASSERT_EQ(Encode(CommandMsg{0.5 * round, 1, 2, 3}, 0, frames[1]), EncodeStatus::kOk);
    ASSERT_EQ(Encode(FaultInjectMsg{FaultMode::kOverrideDelta, 0.5, 3}, 0, frames[2]),
              EncodeStatus::kOk);
    ASSERT_EQ(Encode(RunControlMsg{RunCommand::kStartLockstep, 1000000, 0}, 0, frames[3]),
              EncodeStatus::kOk);
    ASSERT_EQ(Encode(PlantStatusMsg{PlantMode::kLockstep, static_cast<uint32_t>(rng()), 0,
                                    kProtocolVersion, 4},
                     0, frames[4]),
              EncodeStatus::kOk);
    ASSERT_EQ(
        Encode(FirmwareStatusMsg{TaskState::kRunning, 1, 2, 0, kProtocolVersion, 5}, 0, frames[5]),
        EncodeStatus::kOk);
    for (const CanFrame& good : frames) {
      ASSERT_EQ(DecodeAsEverything(good), 1);
      for (unsigned bit = 0; bit < 8U * good.dlc; ++bit) {
        CanFrame bad = good;
        bad.data[bit / 8] = static_cast<uint8_t>(bad.data[bit / 8] ^ (1U << (bit % 8)));
        // A flip inside the reserved byte of Command still fails the CRC.
        EXPECT_EQ(DecodeAsEverything(bad), 0) << "id " << good.id << " bit " << bit;
      }
    }
  }
}

TEST(ProtocolFuzzTest, DlcAbove8DoesNotReadPastTheArray) {
  CanFrame frame;
  ASSERT_EQ(Encode(StateMsg{1.0, 1.0, 1}, 0, frame), EncodeStatus::kOk);
  frame.dlc = 255;
  EXPECT_EQ(DecodeAsEverything(frame), 0);
  EXPECT_EQ(E2eCrc(kStateDataId, frame), E2eCrc(kStateDataId, [&] {
              CanFrame f = frame;
              f.dlc = 8;
              return f;
            }()));
}

}  // namespace
}  // namespace hil::protocol
