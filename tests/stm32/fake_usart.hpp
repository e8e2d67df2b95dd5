// A fake USART register block that plays the hardware through the driver's
// HardwareHook: a queue of received bytes (each with its SR error flags)
// published one at a time in DR with RXNE, and a transmitter that takes each
// byte written to DR (TXE cleared until it "sends" it).
//
// DR is one register for two data paths on the chip; here a received byte is
// published with bit 31 set (the driver masks DR to 8 bits), so a hook call
// after a write (DR ≤ 0x1FF) is told from one after a read.
#pragma once

#include <cstdint>
#include <deque>
#include <string>

#include "firmware/platform/stm32/usart_registers.hpp"

namespace hil::stm32f4::testing {

class FakeUsart {
 public:
  FakeUsart() { regs.sr = usart::kSrResetValue; }

  static void Hook(void* self) { static_cast<FakeUsart*>(self)->Step(); }

  /// A byte arriving on RX, with the flags the receiver set for it.
  void Receive(std::uint8_t byte, std::uint32_t flags = 0) {
    rx_.push_back({byte, flags});
    if ((regs.sr & usart::kSrRxne) == 0) Publish();
  }
  void Receive(const std::string& bytes) {
    for (const char c : bytes) Receive(static_cast<std::uint8_t>(c));
  }

  /// Bytes the transmitter sent.
  std::string sent;
  /// false: TXE stays clear after a write until SendPending().
  bool transmitter_instant = true;
  void SendPending() {
    if (pending_tx_) {
      sent.push_back(static_cast<char>(pending_byte_));
      pending_tx_ = false;
    }
    regs.sr |= usart::kSrTxe | usart::kSrTc;
  }

  usart::UsartRegisters regs{};

 private:
  struct RxByte {
    std::uint8_t value;
    std::uint32_t flags;
  };
  static constexpr std::uint32_t kPublished = 1U << 31;

  void Step() {
    const std::uint32_t dr = regs.dr;
    if ((dr & kPublished) == 0) {  // the driver wrote DR
      pending_byte_ = static_cast<std::uint8_t>(dr);
      pending_tx_ = true;
      regs.sr &= ~(usart::kSrTxe | usart::kSrTc);
      if (transmitter_instant) SendPending();
      regs.dr = published_;  // the receive path is untouched by a write
      return;
    }
    // The driver read DR after SR: RXNE and this byte's errors clear.
    regs.sr &= ~(usart::kSrRxne | usart::kSrErrors);
    regs.dr = 0;
    published_ = 0;
    if (!rx_.empty()) Publish();
  }

  void Publish() {
    if (rx_.empty()) return;
    const RxByte b = rx_.front();
    rx_.pop_front();
    published_ = kPublished | b.value;
    regs.dr = published_;
    regs.sr |= usart::kSrRxne | b.flags;
  }

  std::deque<RxByte> rx_;
  std::uint32_t published_ = 0;
  std::uint8_t pending_byte_ = 0;
  bool pending_tx_ = false;
};

}  // namespace hil::stm32f4::testing
