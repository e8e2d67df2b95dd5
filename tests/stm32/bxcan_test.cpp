#include "firmware/platform/stm32/bxcan.hpp"

#include <gtest/gtest.h>

#include "tests/stm32/fake_bxcan.hpp"

namespace hil::stm32f4 {
namespace {

using namespace bxcan;  // NOLINT: register bit names
using testing::FakeBxCan;

protocol::CanFrame MakeFrame(std::uint32_t id, std::uint8_t dlc) {
  protocol::CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (std::uint8_t i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(0x10 + i);
  return f;
}

class BxCanTest : public ::testing::Test {
 protected:
  FakeBxCan fake;
  BxCan can{fake.regs, &FakeBxCan::Hook, &fake};
};

TEST_F(BxCanTest, InitLeavesSleepPassesThroughInitModeAndEndsInNormalMode) {
  ASSERT_EQ(can.Init(BxCanConfig{}), BxCanStatus::kOk);
  EXPECT_EQ(fake.regs.mcr & (kMcrInrq | kMcrSleep), 0U);
  EXPECT_EQ(fake.regs.msr & (kMsrInak | kMsrSlak), 0U);
}

TEST_F(BxCanTest, InitProgramsOneMegabitFrom42MHzWithDocumentedOptions) {
  ASSERT_EQ(can.Init(BxCanConfig{}), BxCanStatus::kOk);
  // BRP 3, TS1 11 tq, TS2 2 tq, SJW 2 tq, fields hold value - 1.
  EXPECT_EQ(fake.regs.btr, (2U << 24) - (1U << 24) + (1U << 20) + (10U << 16) + 2U);
  EXPECT_EQ(fake.regs.btr, 0x011A0002U);
  EXPECT_NE(fake.regs.mcr & kMcrAbom, 0U);
  EXPECT_NE(fake.regs.mcr & kMcrTxfp, 0U);
  EXPECT_EQ(fake.regs.mcr & (kMcrAwum | kMcrNart | kMcrRflm | kMcrTtcm), 0U);
}

TEST_F(BxCanTest, InitMapsOptionsToMcrAndBtr) {
  BxCanConfig config;
  config.automatic_bus_off_recovery = false;
  config.no_automatic_retransmission = true;
  config.loopback = true;
  config.silent = true;
  ASSERT_EQ(can.Init(config), BxCanStatus::kOk);
  EXPECT_EQ(fake.regs.mcr & kMcrAbom, 0U);
  EXPECT_NE(fake.regs.mcr & kMcrNart, 0U);
  EXPECT_NE(fake.regs.btr & kBtrLbkm, 0U);
  EXPECT_NE(fake.regs.btr & kBtrSilm, 0U);
}

TEST_F(BxCanTest, InitTimesOutWhenHardwareNeverAcknowledgesInitRequest) {
  fake.acknowledges_init = false;
  BxCanConfig config;
  config.mode_change_polls = 50;
  EXPECT_EQ(can.Init(config), BxCanStatus::kEnterInitTimeout);
}

TEST_F(BxCanTest, InitTimesOutWhenBusNeverShowsElevenRecessiveBits) {
  fake.bus_idle = false;
  BxCanConfig config;
  config.mode_change_polls = 50;
  EXPECT_EQ(can.Init(config), BxCanStatus::kLeaveInitTimeout);
  EXPECT_NE(fake.regs.msr & kMsrInak, 0U);
}

TEST_F(BxCanTest, InitRefusesBitrateTheClockCannotDivide) {
  BxCanConfig config;
  config.apb1_clock_hz = 7'000'000;  // 7 tq per bit at 1 Mbit/s: below the minimum of 8
  EXPECT_EQ(can.Init(config), BxCanStatus::kBitTimingUnreachable);
  EXPECT_EQ(fake.regs.mcr, kMcrResetValue);  // untouched
}

TEST(BxCanBitTimingTest, FindsSplitsForCommonRates) {
  const auto t500 = ComputeBitTiming(42'000'000, 500'000, 875);
  ASSERT_TRUE(t500.has_value());
  EXPECT_EQ(42'000'000U / (t500->prescaler * (1U + t500->seg1_tq + t500->seg2_tq)), 500'000U);
  EXPECT_GE(1000U * (1U + t500->seg1_tq) / (1U + t500->seg1_tq + t500->seg2_tq), 850U);
  EXPECT_FALSE(ComputeBitTiming(42'000'000, 0, 875).has_value());
}

TEST_F(BxCanTest, ListFilterHoldsFourStandardIdsInFifo0) {
  ASSERT_EQ(can.SetStandardIdList(2, {0x100, 0x101, 0x7FF, 0x000}), BxCanStatus::kOk);
  EXPECT_EQ(fake.regs.filter[2].fr1, (0x101U << 5) << 16 | (0x100U << 5));
  EXPECT_EQ(fake.regs.filter[2].fr2, (0x000U << 5) << 16 | (0x7FFU << 5));
  EXPECT_NE(fake.regs.fm1r & (1U << 2), 0U);   // list mode
  EXPECT_EQ(fake.regs.fs1r & (1U << 2), 0U);   // 16-bit scale
  EXPECT_EQ(fake.regs.ffa1r & (1U << 2), 0U);  // FIFO 0
  EXPECT_NE(fake.regs.fa1r & (1U << 2), 0U);   // active
  EXPECT_EQ(fake.regs.fmr & kFmrFinit, 0U);    // filters back in active mode
  EXPECT_EQ(fake.regs.fa1r, 1U << 2);          // no other bank touched
}

TEST_F(BxCanTest, MaskFilterComparesMaskedIdAndRequiresStandardDataFrames) {
  ASSERT_EQ(can.SetStandardIdMask(3, 0x120, 0x7F0), BxCanStatus::kOk);
  const std::uint32_t expected =
      ((0x7F0U << 5) | kFilter16Rtr | kFilter16Ide) << 16 | (0x120U << 5);
  EXPECT_EQ(fake.regs.filter[3].fr1, expected);
  EXPECT_EQ(fake.regs.fm1r & (1U << 3), 0U);  // mask mode
  EXPECT_NE(fake.regs.fa1r & (1U << 3), 0U);
  EXPECT_EQ(fake.regs.fmr & kFmrFinit, 0U);
}

TEST_F(BxCanTest, FilterRefusesBanksOfCan2AndIdsBeyondElevenBits) {
  EXPECT_EQ(can.SetStandardIdMask(14, 0, 0), BxCanStatus::kInvalidFilterBank);  // CAN2SB = 14
  EXPECT_EQ(can.SetStandardIdMask(28, 0, 0), BxCanStatus::kInvalidFilterBank);
  EXPECT_EQ(can.SetStandardIdList(0, {0x800, 0, 0, 0}), BxCanStatus::kInvalidId);
  EXPECT_EQ(can.SetStandardIdMask(0, 0x100, 0x800), BxCanStatus::kInvalidId);
  EXPECT_EQ(fake.regs.fa1r, 0U);
}

TEST_F(BxCanTest, TransmitFillsLowestEmptyMailboxAndRequestsIt) {
  fake.bus_accepts = false;
  ASSERT_EQ(can.Transmit(MakeFrame(0x123, 6)), BxCanStatus::kOk);
  EXPECT_EQ(fake.regs.tx[0].tir, 0x123U << 21 | kIrTxrq);
  EXPECT_EQ(fake.regs.tx[0].tdtr, 6U);
  EXPECT_EQ(fake.regs.tx[0].tdlr, 0x13121110U);
  EXPECT_EQ(fake.regs.tx[0].tdhr, 0x17161514U);
  EXPECT_EQ(fake.regs.tsr & kTsrTmeAll, kTsrTme1 | kTsrTme2);
}

TEST_F(BxCanTest, TransmitReportsMailboxesFullWhenThreeFramesArePending) {
  fake.bus_accepts = false;  // nothing leaves: mailboxes stay pending
  EXPECT_EQ(can.Transmit(MakeFrame(0x10, 1)), BxCanStatus::kOk);
  EXPECT_EQ(can.Transmit(MakeFrame(0x11, 1)), BxCanStatus::kOk);
  EXPECT_EQ(can.Transmit(MakeFrame(0x12, 1)), BxCanStatus::kOk);
  EXPECT_EQ(can.Transmit(MakeFrame(0x13, 1)), BxCanStatus::kMailboxesFull);
  EXPECT_EQ(fake.regs.tx[2].tir >> 21, 0x12U);
  EXPECT_EQ(can.counters().tx_queued, 3U);
  EXPECT_EQ(can.counters().tx_mailboxes_full, 1U);
}

TEST_F(BxCanTest, TransmitReusesMailboxOnceHardwareHasSentIt) {
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(can.Transmit(MakeFrame(0x200U + static_cast<std::uint32_t>(i), 8)), BxCanStatus::kOk);
  }
  ASSERT_EQ(fake.sent.size(), 5U);
  EXPECT_EQ(fake.sent[4].rir, 0x204U << 21);
}

TEST_F(BxCanTest, TransmitRefusesInvalidFramesAndBusOff) {
  EXPECT_EQ(can.Transmit(MakeFrame(0x800, 1)), BxCanStatus::kInvalidId);
  EXPECT_EQ(can.Transmit(MakeFrame(0x100, 9)), BxCanStatus::kInvalidDlc);
  fake.regs.esr = kEsrBoff;
  EXPECT_EQ(can.Transmit(MakeFrame(0x100, 1)), BxCanStatus::kBusOff);
  EXPECT_EQ(can.counters().tx_refused_bus_off, 1U);
  EXPECT_TRUE(fake.sent.empty());
}

TEST_F(BxCanTest, ReceiveReportsEmptyFifo) {
  protocol::CanFrame frame;
  EXPECT_EQ(can.Receive(frame), BxCanStatus::kFifoEmpty);
}

TEST_F(BxCanTest, ReceiveReturnsFrameAndReleasesOutputMailbox) {
  fake.Deliver(0x321, {1, 2, 3, 4, 5});
  protocol::CanFrame frame;
  ASSERT_EQ(can.Receive(frame), BxCanStatus::kOk);
  EXPECT_EQ(frame.id, 0x321U);
  EXPECT_EQ(frame.dlc, 5);
  EXPECT_EQ(frame.data[0], 1);
  EXPECT_EQ(frame.data[4], 5);
  EXPECT_EQ(fake.pending(), 0U);
  EXPECT_EQ(can.Receive(frame), BxCanStatus::kFifoEmpty);
}

TEST_F(BxCanTest, ReceiveReportsFifoOverrunAndClearsIt) {
  fake.Deliver(0x1, {1});
  fake.Deliver(0x2, {2});
  fake.Deliver(0x3, {3});
  fake.Deliver(0x4, {4});  // FIFO full: overwrites 0x3 (RFLM = 0), FOVR0 set
  ASSERT_NE(fake.regs.rf0r & kRfrFovr, 0U);
  protocol::CanFrame frame;
  ASSERT_EQ(can.Receive(frame), BxCanStatus::kFifoOverrun);
  EXPECT_EQ(frame.id, 0x1U);
  EXPECT_EQ(fake.regs.rf0r & (kRfrFovr | kRfrFull), 0U);  // cleared by writing 1
  ASSERT_EQ(can.Receive(frame), BxCanStatus::kOk);
  EXPECT_EQ(frame.id, 0x2U);
  ASSERT_EQ(can.Receive(frame), BxCanStatus::kOk);
  EXPECT_EQ(frame.id, 0x4U);
  EXPECT_EQ(can.Receive(frame), BxCanStatus::kFifoEmpty);
  EXPECT_EQ(can.counters().rx_overruns, 1U);
  EXPECT_EQ(can.counters().rx_frames, 3U);
}

TEST_F(BxCanTest, ReceiveDiscardsExtendedAndRemoteFrames) {
  fake.DeliverRaw({(0x12345U << 3) | kIrIde, 8, 0, 0});
  fake.DeliverRaw({(0x55U << 21) | kIrRtr, 0, 0, 0});
  fake.Deliver(0x56, {9, 9});
  protocol::CanFrame frame;
  ASSERT_EQ(can.Receive(frame), BxCanStatus::kOk);
  EXPECT_EQ(frame.id, 0x56U);
  EXPECT_EQ(can.counters().rx_dropped, 2U);
}

TEST_F(BxCanTest, ReceiveClampsDlcAboveEight) {
  fake.DeliverRaw({0x10U << 21, 15, 0x04030201, 0x08070605});
  protocol::CanFrame frame;
  ASSERT_EQ(can.Receive(frame), BxCanStatus::kOk);
  EXPECT_EQ(frame.dlc, 8);
  EXPECT_EQ(frame.data[7], 8);
}

TEST_F(BxCanTest, ErrorStateDecodesWarningPassiveBusOffAndCounters) {
  fake.regs.esr = kEsrEwgf | kEsrEpvf | kEsrBoff | (3U << kEsrLecShift) | (0xF8U << kEsrTecShift) |
                  (0x80U << kEsrRecShift);
  const BxCanErrorState state = can.ReadErrorState();
  EXPECT_TRUE(state.error_warning);
  EXPECT_TRUE(state.error_passive);
  EXPECT_TRUE(state.bus_off);
  EXPECT_EQ(state.last_error, BxCanLastError::kAcknowledgment);
  EXPECT_EQ(state.transmit_errors, 0xF8);
  EXPECT_EQ(state.receive_errors, 0x80);
}

TEST_F(BxCanTest, ErrorStateCountsEachEntryIntoBusOff) {
  fake.regs.esr = kEsrBoff;
  (void)can.ReadErrorState();
  (void)can.ReadErrorState();  // still bus-off: same episode
  EXPECT_EQ(can.counters().bus_off_entries, 1U);
  fake.regs.esr = kEsrEwgf;  // recovered (ABOM), warning remains
  EXPECT_FALSE(can.ReadErrorState().bus_off);
  fake.regs.esr = kEsrBoff;
  EXPECT_TRUE(can.ReadErrorState().bus_off);
  EXPECT_EQ(can.counters().bus_off_entries, 2U);
}

}  // namespace
}  // namespace hil::stm32f4
