// A fuzzer's input bytes read as a stream of small values (the harnesses'
// own, so that the replay driver builds with GCC too, without libFuzzer's
// FuzzedDataProvider). Past the end every read returns 0 and done() holds.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace hil::fuzz {

class FuzzInput {
 public:
  FuzzInput(const uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  [[nodiscard]] bool done() const { return pos_ >= size_; }
  [[nodiscard]] std::size_t remaining() const { return done() ? 0 : size_ - pos_; }

  uint8_t U8() { return done() ? 0 : data_[pos_++]; }
  uint16_t U16() { return static_cast<uint16_t>(U8() | (U8() << 8)); }
  uint32_t U32() { return static_cast<uint32_t>(U16()) | (static_cast<uint32_t>(U16()) << 16); }
  int32_t I32() { return static_cast<int32_t>(U32()); }
  bool Bit() { return (U8() & 1U) != 0; }

 private:
  const uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// A broken invariant: print it and abort, which libFuzzer (and the replay
/// driver's test) report as a finding, with the input that caused it.
[[noreturn]] inline void Fail(const char* file, int line, const char* what) {
  std::fprintf(stderr, "%s:%d: fuzz invariant broken: %s\n", file, line, what);
  std::abort();
}

}  // namespace hil::fuzz

#define HIL_FUZZ_CHECK(cond) \
  ((cond) ? (void)0 : ::hil::fuzz::Fail(__FILE__, __LINE__, #cond))
