// A fake RCC + FLASH interface that plays the hardware through the clock
// tree's hook: HSERDY follows HSEON (when a crystal is fitted), PLLRDY follows
// PLLON (when the PLL locks), SWS follows SW (when the switch completes),
// FLASH_ACR keeps its LATENCY (unless told to drop it), and
// the flash latency and bus prescalers in force at the moment SYSCLK first
// switches to the PLL are recorded.
#pragma once

#include <cstdint>

#include "firmware/platform/stm32/clock_registers.hpp"

namespace hil::stm32f4::testing {

class FakeRcc {
 public:
  FakeRcc() {
    rcc.cr = clock::kCrResetValue;
    rcc.pllcfgr = clock::kPllcfgrResetValue;
  }

  static void Hook(void* self) { static_cast<FakeRcc*>(self)->Step(); }

  bool hse_fitted = true;
  bool pll_locks = true;
  bool switch_completes = true;
  bool flash_takes_latency = true;

  clock::RccRegisters rcc{};
  clock::FlashRegisters flash{};

  /// FLASH_ACR and RCC_CFGR when SWS first reported the PLL (0 if never).
  std::uint32_t acr_at_switch = 0;
  std::uint32_t cfgr_at_switch = 0;
  bool switched_to_pll = false;
  /// RCC_PLLCFGR was written while PLLON was set (the PLL ignores that).
  bool pllcfgr_written_while_on = false;

 private:
  void Step() {
    using namespace clock;  // NOLINT: register bit names
    if (!flash_takes_latency) flash.acr = flash.acr & ~kAcrLatencyMask;
    std::uint32_t cr = rcc.cr;
    cr = SetIf(cr, kCrHseRdy, hse_fitted && (cr & kCrHseOn) != 0);
    if ((cr & kCrPllOn) != 0 && rcc.pllcfgr != last_pllcfgr_ && pll_was_on_) {
      pllcfgr_written_while_on = true;
    }
    cr = SetIf(cr, kCrPllRdy, pll_locks && (cr & kCrPllOn) != 0);
    pll_was_on_ = (cr & kCrPllOn) != 0;
    last_pllcfgr_ = rcc.pllcfgr;
    rcc.cr = cr;
    const std::uint32_t sw = (rcc.cfgr & kCfgrSwMask) >> kCfgrSwShift;
    if (switch_completes || sw != kCfgrSwPll) {
      rcc.cfgr = (rcc.cfgr & ~kCfgrSwsMask) | (sw << kCfgrSwsShift);
    }
    if (!switched_to_pll && (rcc.cfgr & kCfgrSwsMask) == (kCfgrSwPll << kCfgrSwsShift)) {
      switched_to_pll = true;
      acr_at_switch = flash.acr;
      cfgr_at_switch = rcc.cfgr;
    }
  }

  static std::uint32_t SetIf(std::uint32_t value, std::uint32_t bit, bool on) {
    return on ? (value | bit) : (value & ~bit);
  }

  bool pll_was_on_ = false;
  std::uint32_t last_pllcfgr_ = clock::kPllcfgrResetValue;
};

}  // namespace hil::stm32f4::testing
