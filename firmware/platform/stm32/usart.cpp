#include "firmware/platform/stm32/usart.hpp"

namespace hil::stm32f4 {

using namespace usart;  // NOLINT: register bit names

UsartStatus Usart::Init(const UsartConfig& config) {
  const std::uint32_t brr = ComputeBrr(config.clock_hz, config.baud);
  if (brr == 0) return UsartStatus::kBaudUnreachable;
  regs_.cr1 = 0;  // UE = 0 while the frame format is set (RM0090 30.3.2)
  regs_.cr2 = regs_.cr2 & ~kCr2StopMask;
  regs_.cr3 = 0;
  regs_.brr = brr;
  regs_.cr1 = kCr1Ue | kCr1Te | kCr1Re;
  return UsartStatus::kOk;
}

UsartStatus Usart::ReadByte(std::uint8_t& byte) {
  for (;;) {
    const std::uint32_t sr = regs_.sr;
    if ((sr & (kSrRxne | kSrOre)) == 0) return UsartStatus::kEmpty;
    // Reading DR after SR clears RXNE and the error flags of this byte.
    const auto value = static_cast<std::uint8_t>(regs_.dr & 0xFFU);
    HardwareStep();
    if ((sr & kSrOre) != 0) ++counters_.overruns;
    if ((sr & kSrNf) != 0) ++counters_.noise_errors;
    if ((sr & kSrFe) != 0) ++counters_.framing_errors;
    if ((sr & (kSrFe | kSrPe)) != 0 || (sr & kSrRxne) == 0) {
      if ((sr & kSrRxne) != 0) ++counters_.dropped_bytes;
      continue;  // a damaged byte, or ORE without data: look again
    }
    ++counters_.rx_bytes;
    byte = value;
    return UsartStatus::kOk;
  }
}

UsartStatus Usart::WriteByte(std::uint8_t byte) {
  if ((regs_.sr & kSrTxe) == 0) return UsartStatus::kBusy;
  regs_.dr = byte;
  HardwareStep();
  ++counters_.tx_bytes;
  return UsartStatus::kOk;
}

std::size_t UsartSerialPort::DoRead(std::uint8_t* out, std::size_t capacity) {
  std::size_t n = 0;
  if (have_peeked_ && capacity > 0) {
    out[n++] = peeked_;
    have_peeked_ = false;
  }
  while (n < capacity && usart_.ReadByte(out[n]) == UsartStatus::kOk) ++n;
  return n;
}

std::size_t UsartSerialPort::DoWrite(const std::uint8_t* bytes, std::size_t count) {
  std::size_t n = 0;
  while (n < count && usart_.WriteByte(bytes[n]) == UsartStatus::kOk) ++n;
  return n;
}

// No sleeping on a polled UART: one look (a byte read is kept for DoRead).
bool UsartSerialPort::DoWaitReadable(std::int64_t /*timeout_ns*/) {
  if (have_peeked_) return true;
  have_peeked_ = usart_.ReadByte(peeked_) == UsartStatus::kOk;
  return have_peeked_;
}

}  // namespace hil::stm32f4
