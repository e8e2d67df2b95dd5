// The USART driver (firmware/platform/stm32/usart.hpp) on a fake register
// block: RM0090's init order and BRR, polled receive with error flags, a
// transmitter that is busy, and SLCAN frames through UsartSerialPort.
#include "firmware/platform/stm32/usart.hpp"

#include <gtest/gtest.h>

#include "common/bus/slcan_bus.hpp"
#include "tests/stm32/fake_usart.hpp"

namespace hil::stm32f4 {
namespace {

using namespace usart;  // NOLINT: register bit names
using testing::FakeUsart;

class UsartTest : public ::testing::Test {
 protected:
  FakeUsart fake;
  Usart uart{fake.regs, &FakeUsart::Hook, &fake};
};

TEST_F(UsartTest, InitProgramsBrrFrameFormatAndEnablesLast) {
  fake.regs.cr2 = kCr2StopMask | 0x7;  // 2 stop bits and an address from before
  fake.regs.cr3 = 0x300;               // RTS/CTS from before
  ASSERT_EQ(uart.Init(UsartConfig{}), UsartStatus::kOk);
  EXPECT_EQ(fake.regs.brr, 0x2D9U);  // 84 MHz / 115200
  EXPECT_EQ(fake.regs.cr1, kCr1Ue | kCr1Te | kCr1Re);  // 8 data bits, no parity, OVER8 = 0
  EXPECT_EQ(fake.regs.cr2 & kCr2StopMask, 0U);         // 1 stop bit
  EXPECT_EQ(fake.regs.cr3, 0U);                        // no flow control, no DMA
}

TEST_F(UsartTest, InitRefusesAnUnreachableBaud) {
  UsartConfig config;
  config.baud = 10'000'000;  // 84 MHz / 10 Mbit/s < 16
  EXPECT_EQ(uart.Init(config), UsartStatus::kBaudUnreachable);
  EXPECT_EQ(fake.regs.cr1, 0U);  // untouched
  config.baud = 0;
  EXPECT_EQ(uart.Init(config), UsartStatus::kBaudUnreachable);
}

TEST(UsartBrrTest, MatchesRm0090TableForCommonRates) {
  // RM0090 table 136 (f_PCLK = 84 MHz, OVER8 = 0): 9600 → 546.875, 921600 → 5.6875.
  EXPECT_EQ(ComputeBrr(84'000'000, 9'600), 546U * 16 + 14);
  EXPECT_EQ(ComputeBrr(84'000'000, 921'600), 5U * 16 + 11);
  EXPECT_EQ(ComputeBrr(42'000'000, 115'200), 22U * 16 + 13);
}

TEST_F(UsartTest, ReadsBytesInOrderAndReportsEmpty) {
  ASSERT_EQ(uart.Init(UsartConfig{}), UsartStatus::kOk);
  std::uint8_t b = 0;
  EXPECT_EQ(uart.ReadByte(b), UsartStatus::kEmpty);
  fake.Receive("AB");
  ASSERT_EQ(uart.ReadByte(b), UsartStatus::kOk);
  EXPECT_EQ(b, 'A');
  ASSERT_EQ(uart.ReadByte(b), UsartStatus::kOk);
  EXPECT_EQ(b, 'B');
  EXPECT_EQ(uart.ReadByte(b), UsartStatus::kEmpty);
  EXPECT_EQ(uart.counters().rx_bytes, 2U);
}

TEST_F(UsartTest, DropsBytesWithFramingOrParityErrorsAndCountsOverruns) {
  ASSERT_EQ(uart.Init(UsartConfig{}), UsartStatus::kOk);
  fake.Receive('x', kSrFe);   // break / wrong baud: dropped
  fake.Receive('y', kSrPe);   // parity: dropped
  fake.Receive('1', kSrOre);  // kept, but bytes before it were lost
  fake.Receive('2', kSrNf);   // noisy but decided: kept
  std::uint8_t b = 0;
  ASSERT_EQ(uart.ReadByte(b), UsartStatus::kOk);
  EXPECT_EQ(b, '1');
  ASSERT_EQ(uart.ReadByte(b), UsartStatus::kOk);
  EXPECT_EQ(b, '2');
  EXPECT_EQ(uart.ReadByte(b), UsartStatus::kEmpty);
  EXPECT_EQ(uart.counters().dropped_bytes, 2U);
  EXPECT_EQ(uart.counters().framing_errors, 1U);
  EXPECT_EQ(uart.counters().overruns, 1U);
  EXPECT_EQ(uart.counters().noise_errors, 1U);
  EXPECT_EQ(fake.regs.sr & kSrErrors, 0U);  // cleared by the SR-then-DR reads
}

TEST_F(UsartTest, ReceiveInterruptEnableKeepsTheFrameSetupAndPendingFollowsRxne) {
  ASSERT_EQ(uart.Init(UsartConfig{}), UsartStatus::kOk);
  uart.EnableReceiveInterrupt();
  EXPECT_EQ(fake.regs.cr1, kCr1Ue | kCr1Te | kCr1Re | kCr1Rxneie);  // RXNEIE only: no TXEIE
  EXPECT_FALSE(uart.ReceivePending());
  fake.Receive("z");
  EXPECT_TRUE(uart.ReceivePending());
  EXPECT_TRUE(uart.ReceivePending());  // looking reads nothing
  std::uint8_t b = 0;
  ASSERT_EQ(uart.ReadByte(b), UsartStatus::kOk);
  EXPECT_EQ(b, 'z');
  EXPECT_FALSE(uart.ReceivePending());
  fake.regs.sr |= kSrOre;  // an overrun without data still wakes the wait
  EXPECT_TRUE(uart.ReceivePending());
}

TEST_F(UsartTest, WriteWaitsForTxeWithoutBlocking) {
  ASSERT_EQ(uart.Init(UsartConfig{}), UsartStatus::kOk);
  fake.transmitter_instant = false;
  EXPECT_EQ(uart.WriteByte('a'), UsartStatus::kOk);
  EXPECT_EQ(uart.WriteByte('b'), UsartStatus::kBusy);  // DR still full
  fake.SendPending();
  EXPECT_EQ(uart.WriteByte('b'), UsartStatus::kOk);
  fake.SendPending();
  EXPECT_EQ(fake.sent, "ab");
  EXPECT_EQ(uart.counters().tx_bytes, 2U);
}

TEST_F(UsartTest, AWriteDoesNotDisturbAByteWaitingToBeRead) {
  ASSERT_EQ(uart.Init(UsartConfig{}), UsartStatus::kOk);
  fake.Receive('r');
  EXPECT_EQ(uart.WriteByte('w'), UsartStatus::kOk);
  std::uint8_t b = 0;
  ASSERT_EQ(uart.ReadByte(b), UsartStatus::kOk);
  EXPECT_EQ(b, 'r');
  EXPECT_EQ(fake.sent, "w");
}

TEST_F(UsartTest, SlcanFramesCrossThroughTheSerialPort) {
  ASSERT_EQ(uart.Init(UsartConfig{}), UsartStatus::kOk);
  UsartSerialPort port(uart);
  bus::SlcanBus<4> slcan(port, bus::SlcanConfig{bus::SlcanRole::kApplication, 8, 1000});
  slcan.Service(0);
  EXPECT_EQ(fake.sent, "S8\r");
  fake.Receive("\r");
  slcan.Service(1);
  fake.Receive("\r");
  slcan.Service(2);
  ASSERT_TRUE(slcan.IsOpen());
  fake.sent.clear();
  fake.Receive("t1012BEEF\r");
  EXPECT_TRUE(slcan.WaitReadable(0));
  protocol::CanFrame f;
  ASSERT_TRUE(slcan.Receive(f));
  EXPECT_EQ(f.id, 0x101U);
  EXPECT_EQ(f.data[1], 0xEF);
  f.id = 0x102;
  ASSERT_TRUE(slcan.Send(f));
  EXPECT_EQ(fake.sent, "t1022BEEF\r");
}

TEST_F(UsartTest, ABusyTransmitterKeepsTheRestOfALineForLater) {
  ASSERT_EQ(uart.Init(UsartConfig{}), UsartStatus::kOk);
  UsartSerialPort port(uart);
  bus::SlcanBus<4> slcan(port, bus::SlcanConfig{bus::SlcanRole::kAdapter, 8, 0});
  fake.Receive("O\r");
  fake.transmitter_instant = false;
  slcan.Service(0);  // the ack waits in DR
  protocol::CanFrame f;
  f.id = 0x7FF;
  f.dlc = 1;
  ASSERT_TRUE(slcan.Send(f));    // queued whole, not written yet
  EXPECT_FALSE(slcan.TxIdle());  // the lockstep wait must not sleep on it
  for (int i = 0; i < 20; ++i) {
    fake.SendPending();
    slcan.Service(0);
  }
  fake.SendPending();
  EXPECT_EQ(fake.sent, "\rt7FF100\r");
  EXPECT_TRUE(slcan.TxIdle());
}

}  // namespace
}  // namespace hil::stm32f4
