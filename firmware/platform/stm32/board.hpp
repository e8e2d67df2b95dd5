// Board bring-up for CAN1 on an STM32F405 board: peripheral clocks and pins.
// RM0090 6.3.10/6.3.13 (RCC AHB1ENR, APB1ENR), 8.4 (GPIO MODER, AFRH).
// CAN1 on PB8 (RX) / PB9 (TX), alternate function 9 (DS8626 table 9).
// Clocks: ConfigureBoardClocks() runs the clock tree of clock_tree.hpp (HSE +
// PLL to 168 MHz on the F405, 120 MHz on the F205) and returns the clocks in
// use; the constants below are that plan's nominal clocks, used by the images
// that run only under QEMU (SIL, PIL, smoke), whose netduinoplus2/netduino2
// models clock SysTick at 168 / 120 MHz without an RCC model. The STM32F205
// (HIL_STM32F205) has the same RCC enable bits, pins and alternate functions
// for USART1 (RM0033 5.3.10-5.3.14, 6.4).
#pragma once

#include <cstdint>

#include "firmware/platform/stm32/clock_tree.hpp"

namespace hil::stm32f4 {

// F405: 168 / 42 / 84 MHz; F205 (120 MHz maximum, QEMU's netduino2 sysclk): 120 / 30 / 60 MHz.
inline constexpr std::uint32_t kCoreClockHz = kBoardClockPlan.HclkHz();   // HCLK [Hz]
inline constexpr std::uint32_t kApb1ClockHz = kBoardClockPlan.Pclk1Hz();  // PCLK1 [Hz]
inline constexpr std::uint32_t kApb2ClockHz = kBoardClockPlan.Pclk2Hz();  // PCLK2 [Hz]

/// ConfigureClockTree on the chip's RCC and FLASH with kBoardClockPlan: the
/// clocks in use afterwards (HSI 16 MHz when HSE or the PLL never came up).
ClockState ConfigureBoardClocks();

/// Clocks CAN1 and GPIOB and puts PB8/PB9 in AF9 (CAN1).
void EnableCan1();

/// Clocks USART1 and GPIOA and puts PA9 (TX) / PA10 (RX) in AF7 (USART1).
void EnableUsart1();

}  // namespace hil::stm32f4
