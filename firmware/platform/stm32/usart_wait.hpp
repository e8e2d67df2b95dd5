// The PIL image's lockstep wait for the serial line: sleep (WFI) until USART1
// has received a byte, instead of polling SR in a loop.
//
// Why: under QEMU a polling loop keeps one host core busy and takes the
// emulator's global lock on every SR read, while the byte it waits for is
// handed over by QEMU's main loop (one byte per turn while RXNE is set), the
// pty and User-Mode Linux on the same two cores. Sleeping leaves them the CPU.
// On silicon the same wait saves power between frames.
//
// How (ARMv7-M ARM B1.5.19, WFI; RM0090 table 61, USART1 = IRQ 37): PRIMASK
// is set around it, the line is enabled in the NVIC only while masked and its
// pending bit cleared before PRIMASK is restored, so no handler ever runs
// (the vector table keeps USART1 on the unhandled entry). A byte arriving
// between the RXNE check and WFI leaves the line pending, and WFI returns at
// once: nothing is missed.
#pragma once

#include "firmware/platform/stm32/usart.hpp"

namespace hil::stm32f4 {

/// Returns when USART1 has a byte (or an overrun) waiting; at once if it
/// already has. Call with the USART's RXNEIE set (Usart::EnableReceiveInterrupt).
void WaitForUsart1Receive(const Usart& usart);

}  // namespace hil::stm32f4
