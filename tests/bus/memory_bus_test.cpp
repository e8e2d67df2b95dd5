// bus::MemoryBus: the in-process CanBus used by hil-sim and as the fake.
#include "common/bus/memory_bus.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

#include "common/protocol/messages.hpp"

namespace hil::bus {
namespace {

using protocol::CanFrame;

CanFrame Frame(uint32_t id, uint8_t first_byte = 0) {
  CanFrame frame;
  frame.id = id;
  frame.dlc = 8;
  frame.data[0] = first_byte;
  return frame;
}

TEST(MemoryBusTest, FramesCrossInBothDirectionsInOrder) {
  MemoryBus<8> bus;
  ASSERT_TRUE(bus.a().Send(Frame(0x020, 1)));
  ASSERT_TRUE(bus.a().Send(Frame(0x020, 2)));
  ASSERT_TRUE(bus.b().Send(Frame(0x010, 3)));
  CanFrame got;
  ASSERT_TRUE(bus.b().Receive(got));
  EXPECT_EQ(got.data[0], 1);
  ASSERT_TRUE(bus.b().Receive(got));
  EXPECT_EQ(got.data[0], 2);
  EXPECT_FALSE(bus.b().Receive(got));
  ASSERT_TRUE(bus.a().Receive(got));
  EXPECT_EQ(got.id, 0x010U);
  EXPECT_FALSE(bus.a().Receive(got)) << "an endpoint never hears itself";
  EXPECT_EQ(bus.a().Stats().tx, 2U);
  EXPECT_EQ(bus.b().Stats().rx, 2U);
}

TEST(MemoryBusTest, FullRingRefusesAndCountsLikeEnobufs) {
  MemoryBus<3> bus;
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(bus.a().Send(Frame(0x020)));
  EXPECT_FALSE(bus.a().Send(Frame(0x020)));
  EXPECT_EQ(bus.a().Stats().tx_dropped_enobufs, 1U);
  CanFrame got;
  ASSERT_TRUE(bus.b().Receive(got));
  EXPECT_TRUE(bus.a().Send(Frame(0x020))) << "room again after one was read";
}

TEST(MemoryBusTest, InvalidFramesAreRefusedAsTxErrors) {
  MemoryBus<3> bus;
  CanFrame extended = Frame(0x800);
  CanFrame long_frame = Frame(0x010);
  long_frame.dlc = 9;
  EXPECT_FALSE(bus.a().Send(extended));
  EXPECT_FALSE(bus.a().Send(long_frame));
  EXPECT_EQ(bus.a().Stats().tx_errors, 2U);
  EXPECT_FALSE(bus.b().WaitReadable(0));
}

TEST(MemoryBusTest, FiltersHideOtherIdsLikeKernelFilters) {
  MemoryBus<8> bus;
  const IdFilter state_only[] = {MessageFilter(protocol::MessageId::kState)};
  ASSERT_TRUE(bus.b().SetFilters(state_only, 1));
  ASSERT_TRUE(bus.a().Send(Frame(0x020)));
  ASSERT_TRUE(bus.a().Send(Frame(0x013)));
  ASSERT_TRUE(bus.a().Send(Frame(0x100)));
  CanFrame got;
  ASSERT_TRUE(bus.b().Receive(got));
  EXPECT_EQ(got.id, 0x013U);
  EXPECT_FALSE(bus.b().Receive(got));
  const IdFilter too_many[9] = {};
  EXPECT_FALSE(bus.b().SetFilters(too_many, 9));
}

TEST(MemoryBusTest, MessageFilterForOneNodeIsExact) {
  const IdFilter f = MessageFilter(protocol::MessageId::kCommand, 3);
  EXPECT_EQ(f.id, 0x023U);
  EXPECT_EQ(f.mask, 0x7FFU);
}

uint64_t FakeNow(void* context) { return ++*static_cast<uint64_t*>(context); }

TEST(MemoryBusTest, TimestampSourceStampsReceivedFrames) {
  MemoryBus<4> bus;
  uint64_t now = 1000;
  bus.b().SetTimestampSource(&FakeNow, &now);
  ASSERT_TRUE(bus.a().Send(Frame(0x010)));
  ASSERT_TRUE(bus.a().Send(Frame(0x010)));
  CanFrame got;
  ASSERT_TRUE(bus.b().Receive(got));
  EXPECT_EQ(got.rx_timestamp_ns, 1001U);
  ASSERT_TRUE(bus.b().Receive(got));
  EXPECT_EQ(got.rx_timestamp_ns, 1002U);
}

TEST(MemoryBusTest, WaitReadableSaysWhetherAFrameIsWaitingWithoutSleeping) {
  MemoryBus<4> bus;
  EXPECT_FALSE(bus.b().WaitReadable(1000000000));  // returns at once
  ASSERT_TRUE(bus.a().Send(Frame(0x010)));
  EXPECT_TRUE(bus.b().WaitReadable(0));
}

TEST(MemoryBusTest, WorksThroughTheCanBusInterface) {
  MemoryBus<4> bus;
  CanBus& firmware = bus.a();
  CanBus& plant = bus.b();
  CanFrame frame;
  ASSERT_EQ(protocol::Encode(protocol::CommandMsg{0.5, 1, 0, 0}, 0, frame),
            protocol::EncodeStatus::kOk);
  ASSERT_TRUE(firmware.Send(frame));
  CanFrame got;
  ASSERT_TRUE(plant.Receive(got));
  protocol::CommandMsg msg;
  EXPECT_EQ(protocol::Decode(got, msg), protocol::DecodeStatus::kOk);
  EXPECT_EQ(msg.u_Nm, 0.5);
}

TEST(MemoryBusTest, TwoThreadsPassEveryFrameInOrder) {
  MemoryBus<16> bus;
  constexpr uint32_t kFrames = 200000;
  std::thread producer([&bus] {
    for (uint32_t i = 0; i < kFrames;) {
      CanFrame frame = Frame(0x010);
      frame.data[0] = static_cast<uint8_t>(i);
      frame.data[1] = static_cast<uint8_t>(i >> 8);
      frame.data[2] = static_cast<uint8_t>(i >> 16);
      if (bus.a().Send(frame)) ++i;
    }
  });
  uint32_t expected = 0;
  while (expected < kFrames) {
    CanFrame got;
    if (!bus.b().Receive(got)) continue;
    const uint32_t value = got.data[0] | (got.data[1] << 8) | (got.data[2] << 16);
    ASSERT_EQ(value, expected);
    ++expected;
  }
  producer.join();
  EXPECT_EQ(bus.b().Stats().rx, kFrames);
}

}  // namespace
}  // namespace hil::bus
