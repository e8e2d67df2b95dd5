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
  // BRP 3, TS1 10 tq, TS2 3 tq, SJW 3 tq (CiA's 75-80 % at 1 Mbit/s: 11/14),
  // fields hold value - 1.
  EXPECT_EQ(fake.regs.btr, (2U << 24) + (2U << 20) + (9U << 16) + 2U);
  EXPECT_EQ(fake.regs.btr, 0x02290002U);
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

struct CiaCase {
  std::uint32_t clock_hz;
  std::uint32_t bitrate_bps;
  std::uint32_t btr;        // CAN_BTR without LBKM/SILM
  std::uint32_t quanta;     // 1 + TS1 + TS2
  std::uint32_t sample_tq;  // 1 + TS1: the sample point is sample_tq / quanta
};

class BxCanCiaTimingTest : public ::testing::TestWithParam<CiaCase> {};

TEST_P(BxCanCiaTimingTest, HitsBitRateExactlyWithCiaSamplePoint) {
  const CiaCase c = GetParam();
  const auto t = ComputeCiaBitTiming(c.clock_hz, c.bitrate_bps);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(EncodeBitTiming(*t), c.btr);
  EXPECT_EQ(1U + t->seg1_tq + t->seg2_tq, c.quanta);
  EXPECT_EQ(1U + t->seg1_tq, c.sample_tq);
  // Exactly the bit rate: the clock is a whole multiple of rate × quanta.
  EXPECT_EQ(std::uint64_t{t->prescaler} * c.quanta * c.bitrate_bps, c.clock_hz);
  EXPECT_EQ(BitRateOf(*t, c.clock_hz), c.bitrate_bps);
  const SamplePointWindow w = CiaSamplePointWindow(c.bitrate_bps);
  EXPECT_GE(1000U * c.sample_tq, w.min * c.quanta);
  EXPECT_LE(1000U * c.sample_tq, w.max * c.quanta);
  EXPECT_LE(t->sjw_tq, t->seg2_tq);
}

// 42 MHz: the F405's APB1 at 168 MHz; 30 MHz: the F205's at 120 MHz.
INSTANTIATE_TEST_SUITE_P(Apb1Clocks, BxCanCiaTimingTest,
                         ::testing::Values(
                             // 500 k @ 42 MHz: BRP 6, 14 tq, TS1 11, TS2 2, SJW 2: 12/14 = 85.7 %.
                             CiaCase{42'000'000, 500'000, 0x011A0005U, 14, 12},
                             // 1 M @ 42 MHz: BRP 3, 14 tq, TS1 10, TS2 3, SJW 3: 11/14 = 78.6 %.
                             CiaCase{42'000'000, 1'000'000, 0x02290002U, 14, 11},
                             // 500 k @ 30 MHz: BRP 4, 15 tq, TS1 12, TS2 2, SJW 2: 13/15 = 86.7 %.
                             CiaCase{30'000'000, 500'000, 0x011B0003U, 15, 13},
                             // 1 M @ 30 MHz: BRP 2, 15 tq, TS1 11, TS2 3, SJW 3: 12/15 = 80.0 %.
                             CiaCase{30'000'000, 1'000'000, 0x022A0001U, 15, 12},
                             // 1 M @ 16 MHz (HSI fallback, APB1 undivided): 16 tq, 12/16 = 75 %.
                             CiaCase{16'000'000, 1'000'000, 0x033A0000U, 16, 12}));

TEST(BxCanBitTimingTest, RefusesRatesItCannotHitExactly) {
  // 42e6 / 800e3 = 52.5 quanta·prescaler: no integer split.
  EXPECT_FALSE(ComputeCiaBitTiming(42'000'000, 800'000).has_value());
  EXPECT_FALSE(ComputeCiaBitTiming(30'000'000, 800'000).has_value());
  // 7 MHz at 1 Mbit/s: 7 tq, below the minimum of 8.
  EXPECT_FALSE(ComputeCiaBitTiming(7'000'000, 1'000'000).has_value());
  EXPECT_FALSE(ComputeCiaBitTiming(42'000'000, 0).has_value());
}

TEST(BxCanBitTimingTest, RefusesExactRateWhoseSamplePointIsOutsideCiaWindow) {
  // 1.1 MHz at 100 kbit/s: 11 tq, prescaler 1; the sample points nearest
  // 87.5 % are 9/11 = 81.8 % and 10/11 = 90.9 %, both outside 85-90 %.
  EXPECT_FALSE(ComputeCiaBitTiming(1'100'000, 100'000).has_value());
  // The same rate with a chosen sample point is accepted (nearest split).
  EXPECT_TRUE(ComputeBitTiming(1'100'000, 100'000, 875).has_value());
  EXPECT_TRUE(ComputeCiaBitTiming(8'000'000, 500'000).has_value());
}

TEST_F(BxCanTest, InitRefusesRateOutsideCiaWindowWithoutTouchingRegisters) {
  BxCanConfig config;
  config.apb1_clock_hz = 1'100'000;
  config.bitrate_bps = 100'000;
  EXPECT_EQ(can.Init(config), BxCanStatus::kBitTimingUnreachable);
  EXPECT_EQ(fake.regs.mcr, kMcrResetValue);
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
