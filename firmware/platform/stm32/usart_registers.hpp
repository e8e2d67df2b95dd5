// USART register block of the STM32F405 (RM0090 rev 19, section 30.6,
// "USART registers", register map table 152). USART1 at 0x40011000 (APB2),
// USART2 at 0x40004400 and USART3 at 0x40004800 (APB1), USART6 at 0x40011400.
//
// A plain struct of volatile words, so a host test can pass an ordinary
// instance as a fake register block (as bxcan_registers.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

namespace hil::stm32f4::usart {

struct UsartRegisters {
  volatile std::uint32_t sr;    // 0x00 status
  volatile std::uint32_t dr;    // 0x04 data (9 bits)
  volatile std::uint32_t brr;   // 0x08 baud rate: DIV_Mantissa[15:4], DIV_Fraction[3:0]
  volatile std::uint32_t cr1;   // 0x0C control 1
  volatile std::uint32_t cr2;   // 0x10 control 2 (stop bits)
  volatile std::uint32_t cr3;   // 0x14 control 3 (flow control, DMA)
  volatile std::uint32_t gtpr;  // 0x18 guard time / prescaler (smartcard, IrDA)
};

static_assert(offsetof(UsartRegisters, dr) == 0x04);
static_assert(offsetof(UsartRegisters, cr1) == 0x0C);
static_assert(offsetof(UsartRegisters, gtpr) == 0x18);

inline constexpr std::uintptr_t kUsart1Base = 0x40011000;
inline constexpr std::uintptr_t kUsart2Base = 0x40004400;

// SR (30.6.1); reset value 0x00C0 (TXE, TC).
inline constexpr std::uint32_t kSrPe = 1U << 0;    // parity error
inline constexpr std::uint32_t kSrFe = 1U << 1;    // framing error
inline constexpr std::uint32_t kSrNf = 1U << 2;    // noise detected
inline constexpr std::uint32_t kSrOre = 1U << 3;   // overrun: a byte arrived while RXNE was set
inline constexpr std::uint32_t kSrRxne = 1U << 5;  // read data register not empty
inline constexpr std::uint32_t kSrTc = 1U << 6;    // transmission complete
inline constexpr std::uint32_t kSrTxe = 1U << 7;   // transmit data register empty
inline constexpr std::uint32_t kSrResetValue = kSrTxe | kSrTc;
// PE/FE/NF/ORE are cleared by a read of SR followed by a read of DR.
inline constexpr std::uint32_t kSrErrors = kSrPe | kSrFe | kSrNf | kSrOre;

// CR1 (30.6.4).
inline constexpr std::uint32_t kCr1Re = 1U << 2;      // receiver enable
inline constexpr std::uint32_t kCr1Te = 1U << 3;      // transmitter enable
inline constexpr std::uint32_t kCr1Rxneie = 1U << 5;  // RXNE interrupt (the wait of usart_wait.hpp)
inline constexpr std::uint32_t kCr1Pce = 1U << 10;    // parity control
inline constexpr std::uint32_t kCr1M = 1U << 12;      // 9 data bits
inline constexpr std::uint32_t kCr1Ue = 1U << 13;     // USART enable
inline constexpr std::uint32_t kCr1Over8 = 1U << 15;  // oversampling by 8

// CR2 (30.6.5): STOP[13:12] = 00 → 1 stop bit.
inline constexpr std::uint32_t kCr2StopMask = 3U << 12;

}  // namespace hil::stm32f4::usart
