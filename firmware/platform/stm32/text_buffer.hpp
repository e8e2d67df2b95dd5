// A fixed-capacity text line with integer, fixed-decimal and scientific
// formatting, for console output on the MCU without printf (newlib-nano's
// printf family may allocate, and the images link no heap).
// Hardware-free and header-only: unit-tested on the host.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace hil::stm32f4 {

/// Characters beyond the capacity are dropped and `truncated()` reports it.
template <std::size_t kCapacity>
class TextBuffer {
 public:
  TextBuffer& Append(const char* text) {
    while (*text != '\0') Put(*text++);
    return *this;
  }

  TextBuffer& Append(char c) {
    Put(c);
    return *this;
  }

  TextBuffer& AppendUnsigned(std::uint64_t value) {
    char digits[20];  // 2^64 - 1 has 20 decimal digits
    std::size_t n = 0;
    do {
      digits[n++] = static_cast<char>('0' + value % 10U);
      value /= 10U;
    } while (value != 0U);
    while (n > 0) Put(digits[--n]);
    return *this;
  }

  TextBuffer& AppendInt(std::int64_t value) {
    if (value < 0) {
      Put('-');
      // Negate in unsigned arithmetic so INT64_MIN is exact.
      return AppendUnsigned(~static_cast<std::uint64_t>(value) + 1U);
    }
    return AppendUnsigned(static_cast<std::uint64_t>(value));
  }

  TextBuffer& AppendHex(std::uint32_t value, int digits = 8) {
    Append("0x");
    for (int i = digits - 1; i >= 0; --i) {
      Put("0123456789abcdef"[(value >> (4 * i)) & 0xFU]);
    }
    return *this;
  }

  /// `value` rounded to `decimals` (0..9) places, e.g. -0.785398.
  /// |value| ≥ 1e18 and non-finite values print as in AppendScientific.
  TextBuffer& AppendFixed(double value, int decimals) {
    if (!std::isfinite(value) || std::fabs(value) >= 1e18) {
      return AppendScientific(value, 6);
    }
    decimals = Clamp(decimals, 0, 9);
    const std::uint64_t scale = Pow10(decimals);
    if (std::signbit(value)) Put('-');
    // |value| · 10^decimals can exceed 2^64: scale the fraction alone.
    const double whole_part = std::floor(std::fabs(value));
    const double frac_scaled = (std::fabs(value) - whole_part) * static_cast<double>(scale) + 0.5;
    std::uint64_t whole = static_cast<std::uint64_t>(whole_part);
    std::uint64_t frac = static_cast<std::uint64_t>(frac_scaled);
    if (frac >= scale) {  // rounding carried into the integer part
      frac -= scale;
      ++whole;
    }
    AppendUnsigned(whole);
    if (decimals > 0) {
      Put('.');
      AppendPadded(frac, decimals);
    }
    return *this;
  }

  /// `value` as d.ddd…e±XX with `significant` (1..10) significant digits,
  /// e.g. 1.13e-04; "nan", "inf", "-inf" for non-finite values.
  TextBuffer& AppendScientific(double value, int significant) {
    if (std::isnan(value)) return Append("nan");
    if (std::signbit(value)) Put('-');
    double magnitude = std::fabs(value);
    if (std::isinf(magnitude)) return Append("inf");
    significant = Clamp(significant, 1, 10);
    int exponent = 0;
    std::uint64_t mantissa = 0;
    const std::uint64_t low = Pow10(significant - 1);
    if (magnitude > 0.0) {
      // Decade by scaling (no log10/pow: they cost ~4 KiB of flash on the MCU).
      for (double m = magnitude; m >= 10.0; m /= 10.0) ++exponent;
      for (double m = magnitude; m < 1.0; m *= 10.0) --exponent;
      // Scale in two halves so 10^n cannot overflow near the denormals.
      const int n = significant - 1 - exponent;
      mantissa =
          static_cast<std::uint64_t>(magnitude * Pow10Double(n / 2) * Pow10Double(n - n / 2) + 0.5);
      // Rounding can carry into the next decade (9.9996 -> 10.00): renormalise.
      if (mantissa >= low * 10U) {
        mantissa = (mantissa + 5U) / 10U;
        ++exponent;
      }
    }
    AppendUnsigned(mantissa / low);
    if (significant > 1) {
      Put('.');
      AppendPadded(mantissa % low, significant - 1);
    }
    Put('e');
    Put(exponent < 0 ? '-' : '+');
    const int decade = exponent < 0 ? -exponent : exponent;
    AppendPadded(static_cast<std::uint64_t>(decade), decade >= 100 ? 3 : 2);
    return *this;
  }

  /// NUL-terminated contents.
  const char* c_str() const { return data_.data(); }
  std::size_t size() const { return size_; }
  bool truncated() const { return truncated_; }
  void Clear() {
    size_ = 0;
    truncated_ = false;
    data_[0] = '\0';
  }

 private:
  static_assert(kCapacity >= 2, "room for one character and the NUL");

  static int Clamp(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

  static std::uint64_t Pow10(int n) {
    std::uint64_t p = 1;
    while (n-- > 0) p *= 10U;
    return p;
  }

  // 10^n by binary powering: exact for |n| ≤ 22, within a few ulp beyond.
  static double Pow10Double(int n) {
    double result = 1.0;
    double base = 10.0;
    for (unsigned e = static_cast<unsigned>(n < 0 ? -n : n); e != 0U; e >>= 1U) {
      if ((e & 1U) != 0U) result *= base;
      base *= base;
    }
    return n < 0 ? 1.0 / result : result;
  }

  void AppendPadded(std::uint64_t value, int width) {
    char digits[20];
    int n = 0;
    while (n < width && n < 20) {
      digits[n++] = static_cast<char>('0' + value % 10U);
      value /= 10U;
    }
    while (n > 0) Put(digits[--n]);
  }

  void Put(char c) {
    if (size_ + 1 < kCapacity) {
      data_[size_++] = c;
      data_[size_] = '\0';
    } else {
      truncated_ = true;
    }
  }

  std::array<char, kCapacity> data_{};
  std::size_t size_ = 0;
  bool truncated_ = false;
};

}  // namespace hil::stm32f4
