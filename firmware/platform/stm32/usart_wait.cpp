#include "firmware/platform/stm32/usart_wait.hpp"

#include <cstdint>

namespace hil::stm32f4 {
namespace {

// NVIC (ARMv7-M ARM B3.4.2): set-enable, clear-enable, clear-pending banks.
constexpr std::uintptr_t kNvicIser = 0xE000E100;
constexpr std::uintptr_t kNvicIcer = 0xE000E180;
constexpr std::uintptr_t kNvicIcpr = 0xE000E280;
constexpr unsigned kUsart1Irq = 37;  // RM0090 table 61 (RM0033 table 20: the same)
constexpr std::uintptr_t kBank = 4 * (kUsart1Irq / 32);
constexpr std::uint32_t kBit = 1U << (kUsart1Irq % 32);

volatile std::uint32_t& Register(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

}  // namespace

void WaitForUsart1Receive(const Usart& usart) {
  asm volatile("cpsid i" ::: "memory");
  Register(kNvicIcpr + kBank) = kBit;  // a stale edge from a byte already read
  Register(kNvicIser + kBank) = kBit;
  asm volatile("dsb\n\tisb" ::: "memory");
  if (!usart.ReceivePending()) asm volatile("wfi" ::: "memory");
  Register(kNvicIcer + kBank) = kBit;
  Register(kNvicIcpr + kBank) = kBit;
  asm volatile("dsb\n\tisb\n\tcpsie i" ::: "memory");
}

}  // namespace hil::stm32f4
