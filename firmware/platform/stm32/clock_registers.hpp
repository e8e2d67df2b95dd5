// RCC and FLASH interface register blocks of the STM32F405 (RM0090 rev 19:
// 7.3 "RCC registers", register map 7.3.24; 3.9 "Flash interface registers")
// and the STM32F205 (RM0033: 5.3 RCC, 2.4 flash interface), which share the
// layout and every bit used here. RCC at 0x40023800, FLASH at 0x40023C00.
//
// Plain structs of volatile words, so a host test can pass an ordinary
// instance as a fake register block (as bxcan_registers.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

namespace hil::stm32f4::clock {

struct RccRegisters {
  volatile std::uint32_t cr;       // 0x00 clock control
  volatile std::uint32_t pllcfgr;  // 0x04 main PLL configuration
  volatile std::uint32_t cfgr;     // 0x08 clock configuration (switch, prescalers)
  volatile std::uint32_t cir;      // 0x0C clock interrupt
};

struct FlashRegisters {
  volatile std::uint32_t acr;  // 0x00 access control (latency, prefetch, caches)
};

static_assert(offsetof(RccRegisters, pllcfgr) == 0x04);
static_assert(offsetof(RccRegisters, cfgr) == 0x08);

inline constexpr std::uintptr_t kRccBase = 0x40023800;
inline constexpr std::uintptr_t kFlashBase = 0x40023C00;

// RCC_CR (reset 0x0000_XX83: HSI on and ready).
inline constexpr std::uint32_t kCrHsiOn = 1U << 0;
inline constexpr std::uint32_t kCrHsiRdy = 1U << 1;
inline constexpr std::uint32_t kCrHseOn = 1U << 16;
inline constexpr std::uint32_t kCrHseRdy = 1U << 17;
inline constexpr std::uint32_t kCrHseByp = 1U << 18;
inline constexpr std::uint32_t kCrPllOn = 1U << 24;
inline constexpr std::uint32_t kCrPllRdy = 1U << 25;
inline constexpr std::uint32_t kCrResetValue = 0x00000083;

// RCC_PLLCFGR (reset 0x2400_3010): f_VCO = f_in × N / M, SYSCLK = f_VCO / P,
// USB/SDIO = f_VCO / Q.
inline constexpr unsigned kPllcfgrMShift = 0;  // PLLM[5:0], 2..63
inline constexpr std::uint32_t kPllcfgrMMask = 0x3FU << kPllcfgrMShift;
inline constexpr unsigned kPllcfgrNShift = 6;  // PLLN[14:6]
inline constexpr std::uint32_t kPllcfgrNMask = 0x1FFU << kPllcfgrNShift;
inline constexpr unsigned kPllcfgrPShift = 16;  // PLLP[17:16]: 0 → /2, 1 → /4, 2 → /6, 3 → /8
inline constexpr std::uint32_t kPllcfgrPMask = 0x3U << kPllcfgrPShift;
inline constexpr std::uint32_t kPllcfgrSrcHse = 1U << 22;  // PLLSRC: 0 HSI, 1 HSE
inline constexpr unsigned kPllcfgrQShift = 24;             // PLLQ[27:24], 2..15
inline constexpr std::uint32_t kPllcfgrQMask = 0xFU << kPllcfgrQShift;
inline constexpr std::uint32_t kPllcfgrResetValue = 0x24003010;

// RCC_CFGR (reset 0): system clock switch and bus prescalers.
inline constexpr unsigned kCfgrSwShift = 0;  // SW[1:0]: 0 HSI, 1 HSE, 2 PLL
inline constexpr std::uint32_t kCfgrSwMask = 0x3U << kCfgrSwShift;
inline constexpr unsigned kCfgrSwsShift = 2;  // SWS[3:2]: the clock in use, same coding
inline constexpr std::uint32_t kCfgrSwsMask = 0x3U << kCfgrSwsShift;
inline constexpr std::uint32_t kCfgrSwHsi = 0;
inline constexpr std::uint32_t kCfgrSwPll = 2;
inline constexpr unsigned kCfgrHpreShift = 4;  // HPRE[7:4]: 0xxx → /1, 1000 → /2 .. 1111 → /512
inline constexpr std::uint32_t kCfgrHpreMask = 0xFU << kCfgrHpreShift;
inline constexpr unsigned kCfgrPpre1Shift = 10;  // PPRE1[12:10]: 0xx → /1, 100 → /2 .. 111 → /16
inline constexpr std::uint32_t kCfgrPpre1Mask = 0x7U << kCfgrPpre1Shift;
inline constexpr unsigned kCfgrPpre2Shift = 13;  // PPRE2[15:13]: same coding as PPRE1
inline constexpr std::uint32_t kCfgrPpre2Mask = 0x7U << kCfgrPpre2Shift;

// FLASH_ACR (reset 0): wait states and the ART accelerator.
inline constexpr std::uint32_t kAcrLatencyMask = 0x7U;  // LATENCY[2:0]: wait states
inline constexpr std::uint32_t kAcrPrften = 1U << 8;    // prefetch
inline constexpr std::uint32_t kAcrIcen = 1U << 9;      // instruction cache
inline constexpr std::uint32_t kAcrDcen = 1U << 10;     // data cache

}  // namespace hil::stm32f4::clock
