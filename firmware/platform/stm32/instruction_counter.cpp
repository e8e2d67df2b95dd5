#include "firmware/platform/stm32/instruction_counter.hpp"

namespace hil::stm32f4 {
namespace {

// RM0090 section 7.3.13 (RCC_APB1ENR) and 18.4 (TIM2..TIM5 registers).
constexpr std::uintptr_t kRccApb1Enr = 0x40023840;
constexpr std::uint32_t kRccApb1EnrTim2En = 1U << 0;

struct TimerRegisters {
  volatile std::uint32_t cr1;    // 0x00
  volatile std::uint32_t cr2;    // 0x04
  volatile std::uint32_t smcr;   // 0x08
  volatile std::uint32_t dier;   // 0x0C
  volatile std::uint32_t sr;     // 0x10
  volatile std::uint32_t egr;    // 0x14
  volatile std::uint32_t ccmr1;  // 0x18
  volatile std::uint32_t ccmr2;  // 0x1C
  volatile std::uint32_t ccer;   // 0x20
  volatile std::uint32_t cnt;    // 0x24
  volatile std::uint32_t psc;    // 0x28
  volatile std::uint32_t arr;    // 0x2C
};
constexpr std::uintptr_t kTim2Base = 0x40000000;
constexpr std::uint32_t kCr1CounterEnable = 1U << 0;
constexpr std::uint32_t kEgrUpdate = 1U << 0;

TimerRegisters& Tim2() { return *reinterpret_cast<TimerRegisters*>(kTim2Base); }

}  // namespace

void InstructionCounter::Start() {
  *reinterpret_cast<volatile std::uint32_t*>(kRccApb1Enr) |= kRccApb1EnrTim2En;
  Tim2().cr1 = 0;
  Tim2().psc = 0;
  Tim2().arr = 0xFFFFFFFF;
  Tim2().egr = kEgrUpdate;  // load PSC/ARR now
  Tim2().cr1 = kCr1CounterEnable;
}

std::uint32_t InstructionCounter::Now() { return Tim2().cnt; }

}  // namespace hil::stm32f4
