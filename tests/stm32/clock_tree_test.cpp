#include "firmware/platform/stm32/clock_tree.hpp"

#include <gtest/gtest.h>

#include "tests/stm32/fake_rcc.hpp"

namespace hil::stm32f4 {
namespace {

using namespace clock;  // NOLINT: register bit names
using testing::FakeRcc;

class ClockTreeTest : public ::testing::Test {
 protected:
  ClockState Configure(const ClockPlan& plan) {
    ClockTreeOptions options;
    options.ready_polls = 50;
    options.hook = &FakeRcc::Hook;
    options.hook_context = &fake;
    return ConfigureClockTree(fake.rcc, fake.flash, plan, options);
  }
  FakeRcc fake;
};

TEST_F(ClockTreeTest, F405RunsOnPllAt168MHzWithDocumentedRegisterValues) {
  const ClockState s = Configure(kStm32f405Plan);
  EXPECT_EQ(s.source, ClockSource::kPll);
  EXPECT_EQ(s.failure, ClockFailure::kNone);
  EXPECT_EQ(s.sysclk_hz, 168'000'000U);
  EXPECT_EQ(s.hclk_hz, 168'000'000U);
  EXPECT_EQ(s.pclk1_hz, 42'000'000U);
  EXPECT_EQ(s.pclk2_hz, 84'000'000U);
  // PLLM 8, PLLN 336, PLLP /2 (code 0), PLLSRC HSE, PLLQ 7.
  EXPECT_EQ(fake.rcc.pllcfgr, 8U | (336U << 6) | (0U << 16) | (1U << 22) | (7U << 24));
  EXPECT_EQ(fake.rcc.pllcfgr, 0x07405408U);
  // SW = SWS = PLL, HPRE /1 (0000), PPRE1 /4 (101), PPRE2 /2 (100).
  EXPECT_EQ(fake.rcc.cfgr, 0x2U | (0x2U << 2) | (0x5U << 10) | (0x4U << 13));
  EXPECT_EQ(fake.rcc.cfgr, 0x0000940AU);
  // 5 wait states, prefetch, instruction and data cache.
  EXPECT_EQ(fake.flash.acr, 0x00000705U);
  EXPECT_NE(fake.rcc.cr & kCrHseOn, 0U);
  EXPECT_NE(fake.rcc.cr & kCrPllOn, 0U);
  EXPECT_EQ(fake.rcc.cr & kCrHseByp, 0U);
}

TEST_F(ClockTreeTest, WaitStatesAndPrescalersAreInForceBeforeTheSwitch) {
  (void)Configure(kStm32f405Plan);
  ASSERT_TRUE(fake.switched_to_pll);
  EXPECT_EQ(fake.acr_at_switch & kAcrLatencyMask, 5U);
  EXPECT_NE(fake.acr_at_switch & kAcrPrften, 0U);
  EXPECT_EQ(fake.cfgr_at_switch & (kCfgrPpre1Mask | kCfgrPpre2Mask), (0x5U << 10) | (0x4U << 13));
  EXPECT_FALSE(fake.pllcfgr_written_while_on);
}

TEST_F(ClockTreeTest, F205RunsOnPllAt120MHzWithThreeWaitStates) {
  const ClockState s = Configure(kStm32f205Plan);
  EXPECT_EQ(s.source, ClockSource::kPll);
  EXPECT_EQ(s.hclk_hz, 120'000'000U);
  EXPECT_EQ(s.pclk1_hz, 30'000'000U);
  EXPECT_EQ(s.pclk2_hz, 60'000'000U);
  // PLLM 8, PLLN 240, PLLP /2, PLLSRC HSE, PLLQ 5.
  EXPECT_EQ(fake.rcc.pllcfgr, 0x05403C08U);
  EXPECT_EQ(fake.rcc.cfgr, 0x0000940AU);
  EXPECT_EQ(fake.flash.acr, 0x00000703U);
}

TEST_F(ClockTreeTest, MissingCrystalTimesOutAndStaysOnHsiWithHseOff) {
  fake.hse_fitted = false;
  const ClockState s = Configure(kStm32f405Plan);
  EXPECT_EQ(s.source, ClockSource::kHsi);
  EXPECT_EQ(s.failure, ClockFailure::kHseTimeout);
  EXPECT_EQ(s.hclk_hz, 16'000'000U);
  EXPECT_EQ(s.pclk1_hz, 16'000'000U);
  EXPECT_EQ(fake.rcc.cr & (kCrHseOn | kCrPllOn), 0U);
  EXPECT_NE(fake.rcc.cr & kCrHsiOn, 0U);
  EXPECT_EQ(fake.rcc.cfgr, 0U);  // SW = SWS = HSI, prescalers 1
  EXPECT_FALSE(fake.switched_to_pll);
  EXPECT_STREQ(ClockFailureText(s.failure), "HSE not ready");
}

TEST_F(ClockTreeTest, PllThatNeverLocksFallsBackToHsiWithPllAndHseOff) {
  fake.pll_locks = false;
  const ClockState s = Configure(kStm32f405Plan);
  EXPECT_EQ(s.source, ClockSource::kHsi);
  EXPECT_EQ(s.failure, ClockFailure::kPllTimeout);
  EXPECT_EQ(fake.rcc.cr & (kCrHseOn | kCrPllOn), 0U);
  EXPECT_EQ(fake.rcc.cfgr & kCfgrSwsMask, 0U);
}

TEST_F(ClockTreeTest, UnconfirmedSwitchReturnsToHsiWithUndividedBuses) {
  fake.switch_completes = false;
  const ClockState s = Configure(kStm32f405Plan);
  EXPECT_EQ(s.failure, ClockFailure::kSwitchTimeout);
  EXPECT_EQ(s.pclk1_hz, 16'000'000U);
  EXPECT_EQ(fake.rcc.cfgr, 0U);
}

TEST_F(ClockTreeTest, WaitStatesNotTakenByFlashStopTheSwitchToPll) {
  fake.flash_takes_latency = false;
  const ClockState s = Configure(kStm32f405Plan);
  EXPECT_EQ(s.failure, ClockFailure::kFlashLatencyNotSet);
  EXPECT_EQ(s.hclk_hz, 16'000'000U);
  EXPECT_FALSE(fake.switched_to_pll);
  EXPECT_EQ(fake.rcc.cr & (kCrHseOn | kCrPllOn), 0U);
}

TEST_F(ClockTreeTest, PlanTheRegistersCannotEncodeIsRefusedBeforeAnyChange) {
  ClockPlan plan = kStm32f405Plan;
  plan.apb1_divider = 3;
  const ClockState s = Configure(plan);
  EXPECT_EQ(s.failure, ClockFailure::kBadPlan);
  EXPECT_EQ(fake.rcc.pllcfgr, kPllcfgrResetValue);
  EXPECT_EQ(fake.rcc.cr & kCrHseOn, 0U);
  EXPECT_EQ(EncodeBusPrescalers(plan), kBadPrescaler);
  plan = kStm32f405Plan;
  plan.pll_p = 3;
  EXPECT_EQ(EncodePllConfig(plan), 0U);
}

TEST(ClockTreeEncodingTest, AhbAndApbDividersUseTheReferenceManualCodes) {
  ClockPlan plan = kStm32f405Plan;
  plan.ahb_divider = 512;
  plan.apb1_divider = 16;
  plan.apb2_divider = 1;
  EXPECT_EQ(EncodeBusPrescalers(plan), (0xFU << 4) | (0x7U << 10));
  plan.ahb_divider = 32;  // HPRE has no /32
  EXPECT_EQ(EncodeBusPrescalers(plan), kBadPrescaler);
}

}  // namespace
}  // namespace hil::stm32f4
