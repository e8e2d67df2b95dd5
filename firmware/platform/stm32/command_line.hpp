// key=value arguments of an image's command line (semihosting
// SYS_GET_CMDLINE; tools/run-qemu IMAGE key=value ...). Hardware-free.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hil::stm32f4 {

/// The value of `key=` in the space-separated `command_line`, or nullptr.
/// The value runs to the next space or the end.
inline const char* FindArgument(const char* command_line, const char* key) {
  for (const char* word = command_line; *word != '\0';) {
    while (*word == ' ') ++word;
    const char* k = key;
    const char* p = word;
    while (*k != '\0' && *p == *k) ++p, ++k;
    if (*k == '\0' && *p == '=') return p + 1;
    while (*word != '\0' && *word != ' ') ++word;
  }
  return nullptr;
}

/// Parses a non-negative decimal with an optional fraction ("12", "0.5");
/// false on anything else or an empty value.
inline bool ParseDecimal(const char* text, double& value) {
  if (text == nullptr) return false;
  double result = 0.0;
  double scale = 1.0;
  bool digits = false;
  bool fraction = false;
  for (; *text != '\0' && *text != ' '; ++text) {
    if (*text >= '0' && *text <= '9') {
      digits = true;
      if (fraction) {
        scale /= 10.0;
        result += scale * (*text - '0');
      } else {
        result = result * 10.0 + (*text - '0');
      }
    } else if (*text == '.' && !fraction) {
      fraction = true;
    } else {
      return false;
    }
  }
  if (!digits) return false;
  value = result;
  return true;
}

}  // namespace hil::stm32f4
