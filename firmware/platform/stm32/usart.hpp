// USART driver for the STM32F405 (RM0090 chapter 30), polled, 8N1, no flow
// control: the serial line of the SLCAN transport (common/bus/slcan_bus.hpp).
//
// Polled on purpose, as the bxCAN driver: the control task runs in thread
// mode released by the tick (systick.hpp) and reads what has arrived at the
// start of each period. The price is the receive data register: one byte deep,
// so at 115200 bit/s a period must not leave the line unread for more than
// ~87 µs × (bytes the sender may send back to back) — a real board would add
// DMA into a ring; under QEMU the chardev holds bytes back while RXNE is set
// (nothing is lost), which is what the PIL images rely on.
//
// The driver works on a UsartRegisters reference: on the target the block at
// usart::kUsart1Base, in host tests an ordinary instance a fake plays.
#pragma once

#include <cstddef>
#include <cstdint>

#include "common/bus/serial_port.hpp"
#include "firmware/platform/stm32/usart_registers.hpp"

namespace hil::stm32f4 {

enum class UsartStatus : std::uint8_t {
  kOk = 0,
  kBaudUnreachable = 1,  ///< clock/baud gives a divider outside BRR's 1.0 .. 4095.9375
  kEmpty = 16,           ///< nothing received
  kBusy = 17,            ///< the transmit data register is full
};

struct UsartConfig {
  std::uint32_t clock_hz = 84'000'000;  ///< PCLK2 for USART1/6, PCLK1 for USART2/3 [Hz]
  std::uint32_t baud = 115'200;         ///< [bit/s]
};

struct UsartCounters {
  std::uint32_t rx_bytes = 0;
  std::uint32_t tx_bytes = 0;
  std::uint32_t overruns = 0;        ///< ORE: at least one byte lost before this one
  std::uint32_t framing_errors = 0;  ///< FE (a break or a wrong baud rate)
  std::uint32_t noise_errors = 0;    ///< NF (byte kept: the majority vote decided it)
  std::uint32_t dropped_bytes = 0;   ///< bytes read with FE or PE, not handed out
};

/// BRR for OVER8 = 0: USARTDIV = f / (16 × baud) in 12.4 fixed point, i.e.
/// round(f / baud); 0 when the divider is out of range.
constexpr std::uint32_t ComputeBrr(std::uint32_t clock_hz, std::uint32_t baud) {
  if (baud == 0) return 0;
  const std::uint32_t brr = (clock_hz + baud / 2) / baud;
  return brr >= 16 && brr <= 0xFFFF ? brr : 0;
}
// 115200 bit/s from 84 MHz: USARTDIV 45.5729 → 45 + 9/16 (0x2D9): -0.03 %.
static_assert(ComputeBrr(84'000'000, 115'200) == 0x2D9);

class Usart {
 public:
  /// Called after every DR access the hardware answers (a byte taken for
  /// sending, the next received byte); nullptr on the target.
  using HardwareHook = void (*)(void* context);

  explicit Usart(usart::UsartRegisters& registers, HardwareHook hook = nullptr,
                 void* hook_context = nullptr)
      : regs_(registers), hook_(hook), hook_context_(hook_context) {}

  /// Disables, programs 8N1 at config.baud, enables UE | TE | RE.
  [[nodiscard]] UsartStatus Init(const UsartConfig& config);

  /// One received byte. kEmpty when RXNE is clear. Bytes received with a
  /// framing or parity error are dropped (counted), errors cleared either way.
  [[nodiscard]] UsartStatus ReadByte(std::uint8_t& byte);

  /// Puts one byte in DR if TXE; kBusy otherwise. Never waits.
  [[nodiscard]] UsartStatus WriteByte(std::uint8_t byte);

  /// Sets RXNEIE: the USART's interrupt line follows RXNE (and ORE), what
  /// WaitForUsart1Receive (usart_wait.hpp) sleeps on. No handler is needed:
  /// that wait enables the line in the NVIC only while PRIMASK is set.
  void EnableReceiveInterrupt() { regs_.cr1 = regs_.cr1 | usart::kCr1Rxneie; }

  /// A byte waits in DR (RXNE) or an overrun is flagged; nothing is read.
  bool ReceivePending() const { return (regs_.sr & (usart::kSrRxne | usart::kSrOre)) != 0; }

  const UsartCounters& counters() const { return counters_; }

 private:
  void HardwareStep() {
    if (hook_ != nullptr) hook_(hook_context_);
  }

  usart::UsartRegisters& regs_;
  HardwareHook hook_;
  void* hook_context_;
  UsartCounters counters_{};
};

/// The driver as a bus::SerialPort (for bus::SlcanBus).
class UsartSerialPort final : public bus::SerialPort {
 public:
  explicit UsartSerialPort(Usart& usart) : usart_(usart) {}

 private:
  std::size_t DoRead(std::uint8_t* out, std::size_t capacity) override;
  std::size_t DoWrite(const std::uint8_t* bytes, std::size_t count) override;
  bool DoWaitReadable(std::int64_t timeout_ns) override;

  Usart& usart_;
  bool have_peeked_ = false;
  std::uint8_t peeked_ = 0;
};

}  // namespace hil::stm32f4
