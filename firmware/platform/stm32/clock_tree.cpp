#include "firmware/platform/stm32/clock_tree.hpp"

namespace hil::stm32f4 {
namespace {

using namespace clock;  // NOLINT: register bit names

// HPRE code for an AHB divider: 1 → 0b0000, 2 → 0b1000 .. 512 → 0b1111 (no 32).
std::uint32_t AhbCode(std::uint32_t divider) {
  constexpr std::uint32_t kDividers[] = {2, 4, 8, 16, 64, 128, 256, 512};
  if (divider == 1) return 0;
  for (std::uint32_t i = 0; i < 8; ++i) {
    if (kDividers[i] == divider) return 0x8U | i;
  }
  return kBadPrescaler;
}

// PPREx code for an APB divider: 1 → 0b000, 2 → 0b100 .. 16 → 0b111.
std::uint32_t ApbCode(std::uint32_t divider) {
  if (divider == 1) return 0;
  for (std::uint32_t i = 0; i < 4; ++i) {
    if ((2U << i) == divider) return 0x4U | i;
  }
  return kBadPrescaler;
}

class Poller {
 public:
  explicit Poller(const ClockTreeOptions& options) : options_(options) {}
  void Step() const {
    if (options_.hook != nullptr) options_.hook(options_.hook_context);
  }
  // Polls until (reg & mask) == want, at most ready_polls times.
  bool WaitFor(const volatile std::uint32_t& reg, std::uint32_t mask, std::uint32_t want) const {
    for (std::uint32_t i = 0; i <= options_.ready_polls; ++i) {
      if ((reg & mask) == want) return true;
      Step();
    }
    return false;
  }

 private:
  const ClockTreeOptions& options_;
};

// Back to the reset clocks: SYSCLK on HSI, prescalers 1, PLL and HSE off.
// Flash wait states stay as they are (more than HSI needs costs speed only).
ClockState FallBackToHsi(RccRegisters& rcc, const Poller& poll, ClockFailure why) {
  rcc.cr = rcc.cr | kCrHsiOn;
  rcc.cfgr = (rcc.cfgr & ~kCfgrSwMask) | (kCfgrSwHsi << kCfgrSwShift);
  poll.Step();
  (void)poll.WaitFor(rcc.cfgr, kCfgrSwsMask, kCfgrSwHsi << kCfgrSwsShift);
  rcc.cfgr = rcc.cfgr & ~(kCfgrHpreMask | kCfgrPpre1Mask | kCfgrPpre2Mask);
  rcc.cr = rcc.cr & ~(kCrPllOn | kCrHseOn | kCrHseByp);
  poll.Step();
  ClockState state = kHsiClockState;
  state.failure = why;
  return state;
}

}  // namespace

std::uint32_t EncodePllConfig(const ClockPlan& plan) {
  // PLLP: 2 → 0, 4 → 1, 6 → 2, 8 → 3; nothing else.
  if (plan.pll_p < 2 || plan.pll_p > 8 || plan.pll_p % 2 != 0) return 0;
  const std::uint32_t p_code = plan.pll_p / 2 - 1;
  if (plan.pll_m < 2 || plan.pll_m > 63 || plan.pll_n < 50 || plan.pll_n > 432 || plan.pll_q < 2 ||
      plan.pll_q > 15) {
    return 0;
  }
  return (plan.pll_m << kPllcfgrMShift) | (plan.pll_n << kPllcfgrNShift) |
         (p_code << kPllcfgrPShift) | kPllcfgrSrcHse | (plan.pll_q << kPllcfgrQShift);
}

std::uint32_t EncodeBusPrescalers(const ClockPlan& plan) {
  const std::uint32_t hpre = AhbCode(plan.ahb_divider);
  const std::uint32_t ppre1 = ApbCode(plan.apb1_divider);
  const std::uint32_t ppre2 = ApbCode(plan.apb2_divider);
  if (hpre == kBadPrescaler || ppre1 == kBadPrescaler || ppre2 == kBadPrescaler) {
    return kBadPrescaler;
  }
  return (hpre << kCfgrHpreShift) | (ppre1 << kCfgrPpre1Shift) | (ppre2 << kCfgrPpre2Shift);
}

ClockState ConfigureClockTree(RccRegisters& rcc, FlashRegisters& flash, const ClockPlan& plan,
                              const ClockTreeOptions& options) {
  const Poller poll(options);
  const std::uint32_t pllcfgr = EncodePllConfig(plan);
  const std::uint32_t prescalers = EncodeBusPrescalers(plan);
  if (pllcfgr == 0 || prescalers == kBadPrescaler || plan.flash_latency > kAcrLatencyMask) {
    return FallBackToHsi(rcc, poll, ClockFailure::kBadPlan);
  }

  // 1. HSE (crystal, not bypass).
  rcc.cr = (rcc.cr & ~kCrHseByp) | kCrHseOn;
  poll.Step();
  if (!poll.WaitFor(rcc.cr, kCrHseRdy, kCrHseRdy)) {
    return FallBackToHsi(rcc, poll, ClockFailure::kHseTimeout);
  }
  // 2. PLL: programmed while off and not the system clock (it is both unless
  //    a boot loader left it running).
  rcc.cfgr = (rcc.cfgr & ~kCfgrSwMask) | (kCfgrSwHsi << kCfgrSwShift);
  poll.Step();
  (void)poll.WaitFor(rcc.cfgr, kCfgrSwsMask, kCfgrSwHsi << kCfgrSwsShift);
  rcc.cr = rcc.cr & ~kCrPllOn;
  poll.Step();
  (void)poll.WaitFor(rcc.cr, kCrPllRdy, 0);
  rcc.pllcfgr = pllcfgr;
  rcc.cr = rcc.cr | kCrPllOn;
  poll.Step();
  if (!poll.WaitFor(rcc.cr, kCrPllRdy, kCrPllRdy)) {
    return FallBackToHsi(rcc, poll, ClockFailure::kPllTimeout);
  }
  // 3. Flash: wait states for the new HCLK before it runs faster, prefetch and caches.
  //    Read back before the switch (RM0090 3.5.1): a latency not taken means too few.
  flash.acr = plan.flash_latency | kAcrPrften | kAcrIcen | kAcrDcen;
  poll.Step();
  if ((flash.acr & kAcrLatencyMask) != plan.flash_latency) {
    return FallBackToHsi(rcc, poll, ClockFailure::kFlashLatencyNotSet);
  }
  // 4. Prescalers first, so no bus runs above its maximum after the switch.
  rcc.cfgr = (rcc.cfgr & ~(kCfgrHpreMask | kCfgrPpre1Mask | kCfgrPpre2Mask)) | prescalers;
  // 5. The switch, confirmed by SWS.
  rcc.cfgr = (rcc.cfgr & ~kCfgrSwMask) | (kCfgrSwPll << kCfgrSwShift);
  poll.Step();
  if (!poll.WaitFor(rcc.cfgr, kCfgrSwsMask, kCfgrSwPll << kCfgrSwsShift)) {
    return FallBackToHsi(rcc, poll, ClockFailure::kSwitchTimeout);
  }
  return ClockState{ClockSource::kPll, ClockFailure::kNone, plan.SysclkHz(),
                    plan.HclkHz(),     plan.Pclk1Hz(),      plan.Pclk2Hz()};
}

const char* ClockFailureText(ClockFailure failure) {
  switch (failure) {
    case ClockFailure::kNone:
      return "";
    case ClockFailure::kHseTimeout:
      return "HSE not ready";
    case ClockFailure::kPllTimeout:
      return "PLL not locked";
    case ClockFailure::kSwitchTimeout:
      return "switch to PLL not confirmed";
    case ClockFailure::kBadPlan:
      return "clock plan not encodable";
    case ClockFailure::kFlashLatencyNotSet:
      return "flash wait states not taken";
  }
  return "unknown";
}

}  // namespace hil::stm32f4
