// A bus::SerialPort for host tests: bytes the test queues are "received",
// bytes written are collected; the transmitter can be throttled.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/bus/serial_port.hpp"

namespace hil::bus::testing {

class FakeSerialPort final : public SerialPort {
 public:
  void Inject(const std::string& bytes) { rx_ += bytes; }
  /// Everything written since the last Take().
  std::string Take() {
    std::string out;
    out.swap(tx_);
    return out;
  }
  void ReserveTx(std::size_t bytes) { tx_.reserve(bytes); }
  /// At most this many bytes accepted per Write() call (a full data register).
  std::size_t write_limit = static_cast<std::size_t>(-1);
  /// Bytes the transmitter accepts in total before refusing (a stuck line).
  std::size_t write_budget = static_cast<std::size_t>(-1);
  int wait_calls = 0;

 private:
  std::size_t DoRead(std::uint8_t* out, std::size_t capacity) override {
    const std::size_t n = std::min(capacity, rx_.size());
    std::copy_n(rx_.begin(), n, out);
    rx_.erase(0, n);
    return n;
  }
  std::size_t DoWrite(const std::uint8_t* bytes, std::size_t count) override {
    const std::size_t n = std::min({count, write_limit, write_budget});
    tx_.append(reinterpret_cast<const char*>(bytes), n);
    write_budget -= n;
    return n;
  }
  bool DoWaitReadable(std::int64_t /*timeout_ns*/) override {
    ++wait_calls;
    return !rx_.empty();
  }

  std::string rx_;
  std::string tx_;
};

}  // namespace hil::bus::testing
