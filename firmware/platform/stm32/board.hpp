// Board bring-up for CAN1 on an STM32F405 board: peripheral clocks and pins.
// RM0090 6.3.10/6.3.13 (RCC AHB1ENR, APB1ENR), 8.4 (GPIO MODER, AFRH).
// CAN1 on PB8 (RX) / PB9 (TX), alternate function 9 (DS8626 table 9).
// The core clock is assumed at 168 MHz with APB1 at 42 MHz (PLL set up by a
// boot loader or a clock-tree init that QEMU does not need: its netduinoplus2
// model runs at 168 MHz without an RCC model). The STM32F205 (HIL_STM32F205)
// has the same RCC enable bits, pins and alternate functions for USART1
// (RM0033 5.3.10-5.3.14, 6.4), at 120 / 30 / 60 MHz.
#pragma once

#include <cstdint>

namespace hil::stm32f4 {

#if defined(HIL_STM32F205)
// STM32F205 (Cortex-M3): 120 MHz maximum (RM0033 5.2), QEMU's netduino2 sysclk.
inline constexpr std::uint32_t kCoreClockHz = 120'000'000;  // HCLK [Hz]
inline constexpr std::uint32_t kApb1ClockHz = 30'000'000;   // PCLK1 = HCLK / 4 [Hz]
inline constexpr std::uint32_t kApb2ClockHz = 60'000'000;   // PCLK2 = HCLK / 2 [Hz]
#else
inline constexpr std::uint32_t kCoreClockHz = 168'000'000;  // HCLK [Hz]
inline constexpr std::uint32_t kApb1ClockHz = 42'000'000;   // PCLK1 = HCLK / 4 [Hz]
inline constexpr std::uint32_t kApb2ClockHz = 84'000'000;   // PCLK2 = HCLK / 2 [Hz]
#endif

/// Clocks CAN1 and GPIOB and puts PB8/PB9 in AF9 (CAN1).
void EnableCan1();

/// Clocks USART1 and GPIOA and puts PA9 (TX) / PA10 (RX) in AF7 (USART1).
void EnableUsart1();

}  // namespace hil::stm32f4
