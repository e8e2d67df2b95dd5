#include "firmware/platform/stm32/bxcan_bus.hpp"

#include <gtest/gtest.h>

#include "common/protocol/messages.hpp"
#include "tests/stm32/fake_bxcan.hpp"

namespace hil::stm32f4 {
namespace {

using testing::FakeBxCan;

class BxCanBusTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(can.Init(BxCanConfig{}), BxCanStatus::kOk); }
  FakeBxCan fake;
  BxCan can{fake.regs, &FakeBxCan::Hook, &fake};
  BxCanBus bus{can};
};

TEST_F(BxCanBusTest, SendQueuesFrameAndCountsIt) {
  protocol::CanFrame f;
  f.id = 0x21;
  f.dlc = 2;
  EXPECT_TRUE(bus.Send(f));
  ASSERT_EQ(fake.sent.size(), 1U);
  EXPECT_EQ(bus.Stats().tx, 1U);
}

TEST_F(BxCanBusTest, SendCountsFullMailboxesAsEnobufsAndBadFramesAsErrors) {
  fake.bus_accepts = false;
  protocol::CanFrame f;
  f.id = 0x21;
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(bus.Send(f));
  EXPECT_FALSE(bus.Send(f));
  f.id = 0x800;
  EXPECT_FALSE(bus.Send(f));
  EXPECT_EQ(bus.Stats().tx_dropped_enobufs, 1U);
  EXPECT_EQ(bus.Stats().tx_errors, 1U);
}

TEST_F(BxCanBusTest, ReceiveDeliversFramesAfterOverrunAndCountsIt) {
  EXPECT_FALSE(bus.WaitReadable(0));
  for (std::uint16_t id = 1; id <= 4; ++id) fake.Deliver(id, {1});
  EXPECT_TRUE(bus.WaitReadable(0));
  protocol::CanFrame f;
  int received = 0;
  while (bus.Receive(f)) ++received;
  EXPECT_EQ(received, 3);
  EXPECT_EQ(bus.Stats().rx, 3U);
  EXPECT_EQ(bus.Stats().rx_overruns, 1U);
}

TEST_F(BxCanBusTest, MessageFilterBecomesMaskFilterOnStandardIds) {
  ASSERT_EQ(bus.AddFilter(0, bus::MessageFilter(protocol::MessageId::kState, 1)), BxCanStatus::kOk);
  const std::uint32_t id = protocol::MakeCanId(protocol::MessageId::kState, 1);
  EXPECT_EQ(fake.regs.filter[0].fr1 & 0xFFFFU, id << 5);
  EXPECT_EQ(fake.regs.filter[0].fr1 >> 16,
            (0x7FFU << 5) | bxcan::kFilter16Rtr | bxcan::kFilter16Ide);
}

}  // namespace
}  // namespace hil::stm32f4
