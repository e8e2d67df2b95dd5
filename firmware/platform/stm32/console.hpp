// Line-oriented console output over semihosting, formatted by TextBuffer.
#pragma once

#include <cstddef>

#include "firmware/platform/stm32/semihosting.hpp"
#include "firmware/platform/stm32/text_buffer.hpp"

namespace hil::stm32f4 {

/// One console line; 160 characters hold a trajectory row with room to spare.
using ConsoleLine = TextBuffer<160>;

/// Writes `line` and a newline to the host console, then clears `line`.
template <std::size_t kCapacity>
void PrintLine(TextBuffer<kCapacity>& line) {
  line.Append('\n');
  semihosting::Write(line.c_str(), line.size());
  line.Clear();
}

inline void PrintLine(const char* text) {
  ConsoleLine line;
  line.Append(text);
  PrintLine(line);
}

}  // namespace hil::stm32f4
