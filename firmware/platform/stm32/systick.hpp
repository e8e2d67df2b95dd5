// The periodic release of the control task by SysTick.
//
// Where the task runs: in thread mode (main's context), released by the tick.
// SysTick_Handler only counts; ControlTick::WaitForRelease() sleeps in WFI
// until the count moves. Why not run the step inside the ISR:
//  - the ISR stays a few instructions long, so CAN receive interrupts are
//    never delayed behind a control step and their priority alone decides;
//  - an overrun is visible and counted (the count moved by more than one
//    while the step ran) instead of a silently pended, merged interrupt;
//  - the same task code runs as it does on Linux (a loop that waits for the
//    next period, then steps), with no FPU context save in exception entry.
// Cost: wake-up latency of WFI plus the tick ISR (tens of cycles), well below
// one period at the rates used (≤ 10 kHz at 168 MHz).
#pragma once

#include <cstdint>

namespace hil::stm32f4 {

enum class TickError : std::uint8_t {
  kNone = 0,
  kRateZero = 1,
  kReloadOutOfRange = 2,  // core_clock/rate must be in [2, 2^24]
};

class ControlTick {
 public:
  /// Starts SysTick on the processor clock at `rate_hz` with its interrupt.
  [[nodiscard]] static TickError Start(std::uint32_t core_clock_hz, std::uint32_t rate_hz);
  static void Stop();

  /// Sleeps until the next tick. Returns the ticks elapsed since the last
  /// release: 1 when on time, more when the task overran its period.
  static std::uint32_t WaitForRelease();

  /// Ticks since Start() (wraps at 2^32).
  static std::uint32_t Count();
};

}  // namespace hil::stm32f4

extern "C" void SysTick_Handler();
