// Copyright the hil_bench authors.
//
// A byte stream as a serial CAN transport (bus::SlcanBus) sees it: a UART on
// the MCU (stm32f4::UsartSerialPort), a pty or tty on a host, a fake in tests.
// Both directions never block; the one bounded wait is WaitReadable.
//
// Pigweed style, as bus::CanBus: public non-virtual methods, private hooks.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hil::bus {

class SerialPort {
 public:
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  /// Copies up to `capacity` received bytes into `out`; returns how many
  /// (0: nothing waiting). Never blocks.
  [[nodiscard]] std::size_t Read(std::uint8_t* out, std::size_t capacity) {
    return DoRead(out, capacity);
  }

  /// Hands up to `count` bytes to the transmitter; returns how many it took
  /// (fewer when its buffer or the data register is full). Never blocks.
  [[nodiscard]] std::size_t Write(const std::uint8_t* bytes, std::size_t count) {
    return DoWrite(bytes, count);
  }

  /// Waits until a byte can be read or timeout_ns has passed [ns]; 0 polls,
  /// < 0 waits without limit. A port that cannot sleep (a polled UART) polls.
  [[nodiscard]] bool WaitReadable(std::int64_t timeout_ns) { return DoWaitReadable(timeout_ns); }

 protected:
  SerialPort() = default;
  ~SerialPort() = default;  // not virtual: never deleted through a SerialPort*

 private:
  virtual std::size_t DoRead(std::uint8_t* out, std::size_t capacity) = 0;
  virtual std::size_t DoWrite(const std::uint8_t* bytes, std::size_t count) = 0;
  virtual bool DoWaitReadable(std::int64_t timeout_ns) = 0;
};

}  // namespace hil::bus
