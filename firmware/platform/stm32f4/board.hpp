// Board bring-up for CAN1 on an STM32F405 board: peripheral clocks and pins.
// RM0090 6.3.10/6.3.13 (RCC AHB1ENR, APB1ENR), 8.4 (GPIO MODER, AFRH).
// CAN1 on PB8 (RX) / PB9 (TX), alternate function 9 (DS8626 table 9).
// The core clock is assumed at 168 MHz with APB1 at 42 MHz (PLL set up by a
// boot loader or a clock-tree init that QEMU does not need: its netduinoplus2
// model runs at 168 MHz without an RCC model).
#pragma once

#include <cstdint>

namespace hil::stm32f4 {

inline constexpr std::uint32_t kCoreClockHz = 168'000'000;  // HCLK [Hz]
inline constexpr std::uint32_t kApb1ClockHz = 42'000'000;   // PCLK1 = HCLK / 4 [Hz]
inline constexpr std::uint32_t kApb2ClockHz = 84'000'000;   // PCLK2 = HCLK / 2 [Hz]

/// Clocks CAN1 and GPIOB and puts PB8/PB9 in AF9 (CAN1).
void EnableCan1();

/// Clocks USART1 and GPIOA and puts PA9 (TX) / PA10 (RX) in AF7 (USART1).
void EnableUsart1();

}  // namespace hil::stm32f4
