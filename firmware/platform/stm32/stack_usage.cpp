#include "firmware/platform/stm32/stack_usage.hpp"

#include <cstdint>

extern "C" std::uint32_t __stack_start[];  // NOLINT: linker script symbols
extern "C" std::uint32_t __stack_end[];

namespace hil::stm32f4 {
namespace {
constexpr std::uint32_t kStackPaint = 0x5A5AA5A5;  // as STACK_PAINT in startup.S
}  // namespace

std::size_t StackSizeBytes() {
  return static_cast<std::size_t>(__stack_end - __stack_start) * sizeof(std::uint32_t);
}

std::size_t StackHighWaterBytes() {
  const volatile std::uint32_t* word = __stack_start;
  while (word < __stack_end && *word == kStackPaint) ++word;
  return static_cast<std::size_t>(__stack_end - word) * sizeof(std::uint32_t);
}

}  // namespace hil::stm32f4
