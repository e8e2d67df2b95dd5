// The clock tree: HSE crystal through the main PLL to SYSCLK, the AHB/APB
// prescalers and the flash wait states (RM0090 6.2-6.3 and 3.5.1 for the
// STM32F405; RM0033 5.2-5.3 and 2.3.3 for the STM32F205).
//
// Sequence (ConfigureClockTree): HSE on, PLL programmed and on, flash wait
// states + prefetch + caches, bus prescalers, then the switch to the PLL.
// Each ready bit is polled a bounded number of times; when HSE never becomes
// ready, the PLL never locks or the switch is never confirmed, the chip stays
// on (or returns to) the 16 MHz HSI with every bus undivided, and the result
// says which clock runs and why. QEMU's netduinoplus2/netduino2 leave RCC and
// FLASH unimplemented (reads 0, writes ignored), so the images take the
// timeout path there and go on running.
//
// The F405 needs voltage scale 1 (PWR_CR.VOS = 1) for 168 MHz: that is its
// reset value, so it is left alone. Both plans assume VDD 2.7-3.6 V.
#pragma once

#include <cstdint>

#include "firmware/platform/stm32/clock_registers.hpp"

namespace hil::stm32f4 {

/// HSE crystal of the common STM32F405/F205 boards (8 MHz on ST's Discovery
/// and most third-party boards; change here for a 12, 16 or 25 MHz crystal
/// and recompute pll_m so that f_HSE / M stays 1 MHz).
inline constexpr std::uint32_t kHseCrystalHz = 8'000'000;
/// Internal RC oscillator: the reset clock and the fallback.
inline constexpr std::uint32_t kHsiHz = 16'000'000;

struct ClockPlan {
  std::uint32_t hse_hz;         ///< [Hz]
  std::uint32_t pll_m;          ///< f_VCO,in = f_HSE / M (1..2 MHz; 2 MHz limits jitter)
  std::uint32_t pll_n;          ///< f_VCO = f_VCO,in × N
  std::uint32_t pll_p;          ///< SYSCLK = f_VCO / P (2, 4, 6, 8)
  std::uint32_t pll_q;          ///< USB/SDIO = f_VCO / Q (48 MHz for USB)
  std::uint32_t ahb_divider;    ///< HCLK = SYSCLK / this (1, 2, 4 .. 512)
  std::uint32_t apb1_divider;   ///< PCLK1 = HCLK / this (1, 2, 4, 8, 16)
  std::uint32_t apb2_divider;   ///< PCLK2 = HCLK / this
  std::uint32_t flash_latency;  ///< wait states [cycles]

  constexpr std::uint32_t VcoHz() const { return hse_hz / pll_m * pll_n; }
  constexpr std::uint32_t SysclkHz() const { return VcoHz() / pll_p; }
  constexpr std::uint32_t HclkHz() const { return SysclkHz() / ahb_divider; }
  constexpr std::uint32_t Pclk1Hz() const { return HclkHz() / apb1_divider; }
  constexpr std::uint32_t Pclk2Hz() const { return HclkHz() / apb2_divider; }
  constexpr std::uint32_t UsbHz() const { return VcoHz() / pll_q; }
};

/// STM32F405: 8 MHz / 8 × 336 = 336 MHz VCO; / 2 = 168 MHz SYSCLK and HCLK,
/// / 7 = 48 MHz USB; APB1 / 4 = 42 MHz (max 42), APB2 / 2 = 84 MHz (max 84);
/// 5 wait states (RM0090 table 10: 150 < HCLK ≤ 168 MHz at 2.7-3.6 V).
inline constexpr ClockPlan kStm32f405Plan{kHseCrystalHz, 8, 336, 2, 7, 1, 4, 2, 5};
/// STM32F205: 8 MHz / 8 × 240 = 240 MHz VCO; / 2 = 120 MHz, / 5 = 48 MHz USB;
/// APB1 / 4 = 30 MHz (max 30), APB2 / 2 = 60 MHz (max 60); 3 wait states
/// (RM0033 table 8: 90 < HCLK ≤ 120 MHz at 2.7-3.6 V).
inline constexpr ClockPlan kStm32f205Plan{kHseCrystalHz, 8, 240, 2, 5, 1, 4, 2, 3};

static_assert(kStm32f405Plan.SysclkHz() == 168'000'000);
static_assert(kStm32f405Plan.Pclk1Hz() == 42'000'000);
static_assert(kStm32f405Plan.Pclk2Hz() == 84'000'000);
static_assert(kStm32f405Plan.UsbHz() == 48'000'000);
static_assert(kStm32f205Plan.SysclkHz() == 120'000'000);
static_assert(kStm32f205Plan.Pclk1Hz() == 30'000'000);
static_assert(kStm32f205Plan.Pclk2Hz() == 60'000'000);
static_assert(kStm32f205Plan.UsbHz() == 48'000'000);
// VCO input 1-2 MHz; VCO output 192-432 MHz (the F205's range, inside the F405's 100-432).
static_assert(kStm32f405Plan.hse_hz / kStm32f405Plan.pll_m == 1'000'000);
static_assert(kStm32f405Plan.VcoHz() >= 192'000'000 && kStm32f405Plan.VcoHz() <= 432'000'000);
static_assert(kStm32f205Plan.VcoHz() >= 192'000'000 && kStm32f205Plan.VcoHz() <= 432'000'000);

#if defined(HIL_STM32F205)
inline constexpr ClockPlan kBoardClockPlan = kStm32f205Plan;
#else
inline constexpr ClockPlan kBoardClockPlan = kStm32f405Plan;
#endif

enum class ClockSource : std::uint8_t { kHsi = 0, kPll = 2 };

/// Why the tree stayed on HSI (kNone: it runs on the PLL).
enum class ClockFailure : std::uint8_t {
  kNone = 0,
  kHseTimeout = 1,          ///< HSERDY never set: no crystal, or no RCC (QEMU)
  kPllTimeout = 2,          ///< PLLRDY never set
  kSwitchTimeout = 3,       ///< SWS never reported the PLL
  kBadPlan = 4,             ///< a divider the registers cannot encode
  kFlashLatencyNotSet = 5,  ///< FLASH_ACR read back another LATENCY than written
};

/// The clocks in use after ConfigureClockTree.
struct ClockState {
  ClockSource source;
  ClockFailure failure;
  std::uint32_t sysclk_hz;  ///< [Hz]
  std::uint32_t hclk_hz;    ///< core, SysTick [Hz]
  std::uint32_t pclk1_hz;   ///< APB1: bxCAN, USART2/3, TIM2..7 [Hz]
  std::uint32_t pclk2_hz;   ///< APB2: USART1/6 [Hz]
};

/// Reset clocks: HSI, every prescaler 1.
inline constexpr ClockState kHsiClockState{
    ClockSource::kHsi, ClockFailure::kNone, kHsiHz, kHsiHz, kHsiHz, kHsiHz};

/// RCC_PLLCFGR for `plan` (HSE source); 0 when a field is out of range.
std::uint32_t EncodePllConfig(const ClockPlan& plan);
/// RCC_CFGR's HPRE, PPRE1 and PPRE2 fields for `plan`; kBadPrescaler when a
/// divider is not one the fields encode.
inline constexpr std::uint32_t kBadPrescaler = ~0U;
std::uint32_t EncodeBusPrescalers(const ClockPlan& plan);

struct ClockTreeOptions {
  /// Polls per ready bit: tens of ms at 16 MHz (a crystal starts in ~2 ms).
  std::uint32_t ready_polls = 100'000;
  /// Called after every register write the hardware answers and on every poll
  /// (nullptr on the target; a host fake plays the RCC through it).
  void (*hook)(void* context) = nullptr;
  void* hook_context = nullptr;
};

/// Brings the clock tree up per `plan`; on any timeout leaves the chip on HSI
/// (HSE and PLL off, prescalers 1) and says so.
ClockState ConfigureClockTree(clock::RccRegisters& rcc, clock::FlashRegisters& flash,
                              const ClockPlan& plan, const ClockTreeOptions& options = {});

/// The reason in words for the banner: "HSE not ready", "PLL not locked", ...
/// ("" for kNone).
const char* ClockFailureText(ClockFailure failure);

}  // namespace hil::stm32f4
