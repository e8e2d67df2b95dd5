// A free-running 32-bit counter for measuring the cost of code on the target.
//
// Under QEMU with `-icount shift=0` the virtual clock advances exactly 1 ns
// per executed instruction, and QEMU's STM32F2xx/F405 timer model derives
// TIMx_CNT from that clock at 1 GHz (its "clock-frequency"), so TIM2_CNT with
// prescaler 0 counts executed instructions, deterministically. QEMU 7.2 does
// not model the DWT cycle counter (DWT_CYCCNT reads as zero), and SysTick
// runs at the 168 MHz core clock, i.e. one count per ~6 instructions.
// On real silicon TIM2 counts at the APB1 timer clock (84 MHz) instead: the
// figures are then timer ticks, not instructions.
#pragma once

#include <cstdint>

namespace hil::stm32f4 {

class InstructionCounter {
 public:
  /// Enables TIM2 (RCC APB1ENR.TIM2EN) free-running, prescaler 0, full range.
  static void Start();
  static std::uint32_t Now();
};

}  // namespace hil::stm32f4
