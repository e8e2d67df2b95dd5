// Stack high-water mark: Reset_Handler paints the stack region (linker script
// symbols __stack_start/__stack_end) before anything runs on it; the deepest
// word no longer holding the paint is the most stack ever used.
#pragma once

#include <cstddef>

namespace hil::stm32f4 {

/// Bytes of the stack region (HIL_STACK_SIZE in stm32f405.ld).
std::size_t StackSizeBytes();

/// Bytes of stack used so far (a lower bound if code wrote the paint value).
std::size_t StackHighWaterBytes();

}  // namespace hil::stm32f4
