#include "firmware/platform/stm32/systick.hpp"

namespace hil::stm32f4 {
namespace {

// ARMv7-M ARM B3.3: SysTick at 0xE000E010.
struct SysTickRegisters {
  volatile std::uint32_t ctrl;
  volatile std::uint32_t load;
  volatile std::uint32_t val;
  volatile std::uint32_t calib;
};
constexpr std::uintptr_t kSysTickBase = 0xE000E010;
constexpr std::uint32_t kCtrlEnable = 1U << 0;
constexpr std::uint32_t kCtrlTickInt = 1U << 1;
constexpr std::uint32_t kCtrlProcessorClock = 1U << 2;
constexpr std::uint32_t kMaxReload = 0x00FFFFFF;

SysTickRegisters& SysTick() { return *reinterpret_cast<SysTickRegisters*>(kSysTickBase); }

// Written by the ISR, read by thread mode; a 32-bit aligned access is atomic.
volatile std::uint32_t g_tick_count = 0;
std::uint32_t g_last_release = 0;

}  // namespace

TickError ControlTick::Start(std::uint32_t core_clock_hz, std::uint32_t rate_hz) {
  if (rate_hz == 0) return TickError::kRateZero;
  const std::uint32_t counts = core_clock_hz / rate_hz;
  if (counts < 2 || counts - 1 > kMaxReload) return TickError::kReloadOutOfRange;
  SysTick().ctrl = 0;
  SysTick().load = counts - 1;
  SysTick().val = 0;
  g_last_release = g_tick_count;
  SysTick().ctrl = kCtrlEnable | kCtrlTickInt | kCtrlProcessorClock;
  return TickError::kNone;
}

void ControlTick::Stop() { SysTick().ctrl = 0; }

std::uint32_t ControlTick::WaitForRelease() {
  // PRIMASK set around the check-then-sleep: a tick arriving between the
  // check and WFI stays pending and wakes WFI instead of being missed.
  for (;;) {
    asm volatile("cpsid i" ::: "memory");
    const std::uint32_t now = g_tick_count;
    if (now != g_last_release) {
      asm volatile("cpsie i" ::: "memory");
      const std::uint32_t elapsed = now - g_last_release;
      g_last_release = now;
      return elapsed;
    }
    asm volatile("wfi\n\tcpsie i" ::: "memory");
  }
}

std::uint32_t ControlTick::Count() { return g_tick_count; }

}  // namespace hil::stm32f4

// Interrupt context: count only (see systick.hpp).
extern "C" void SysTick_Handler() { hil::stm32f4::g_tick_count = hil::stm32f4::g_tick_count + 1; }
