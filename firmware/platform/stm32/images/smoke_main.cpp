// First-light image: FPU and start-up, Eigen fixed-size math, console output
// and exit status by semihosting, the SysTick release and the instruction
// counter. tests/qemu/ runs it and checks its output.
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>

#include "firmware/platform/stm32/board.hpp"
#include "firmware/platform/stm32/command_line.hpp"
#include "firmware/platform/stm32/console.hpp"
#include "firmware/platform/stm32/instruction_counter.hpp"
#include "firmware/platform/stm32/semihosting.hpp"
#include "firmware/platform/stm32/systick.hpp"

namespace {

using hil::stm32f4::ConsoleLine;
using hil::stm32f4::PrintLine;

#if defined(HIL_STM32F205)
constexpr char kChipLine[] = "hil-mcu-smoke: STM32F205 (Cortex-M3, soft-float) image up";
#else
constexpr char kChipLine[] = "hil-mcu-smoke: STM32F405 image up";
#endif
constexpr std::uint32_t kTickRateHz = 1000;
constexpr int kTicksToWait = 5;

int CheckEigen() {
  Eigen::Matrix4f a;
  a << 4, 1, 0, 0,  //
      1, 4, 1, 0,   //
      0, 1, 4, 1,   //
      0, 0, 1, 4;
  const Eigen::Vector4f b(1.0F, 2.0F, 3.0F, 4.0F);
  const Eigen::Vector4f x = a.partialPivLu().solve(b);
  const float residual = (a * x - b).norm();
  ConsoleLine line;
  line.Append("eigen: x =");
  for (int i = 0; i < 4; ++i) line.Append(' ').AppendFixed(static_cast<double>(x(i)), 6);
  line.Append(" residual ").AppendScientific(static_cast<double>(residual), 3);
  PrintLine(line);
  line.Append("tanh(0.5f) = ").AppendFixed(static_cast<double>(std::tanh(0.5F)), 7);
  PrintLine(line);
  return residual < 1e-5F ? 0 : 1;
}

int CheckTick() {
  if (hil::stm32f4::ControlTick::Start(hil::stm32f4::kCoreClockHz, kTickRateHz) !=
      hil::stm32f4::TickError::kNone) {
    PrintLine("systick: start failed");
    return 1;
  }
  std::uint32_t releases = 0;
  for (int i = 0; i < kTicksToWait; ++i) releases += hil::stm32f4::ControlTick::WaitForRelease();
  hil::stm32f4::ControlTick::Stop();
  ConsoleLine line;
  line.Append("systick: ")
      .AppendUnsigned(releases)
      .Append(" ticks in ")
      .AppendInt(kTicksToWait)
      .Append(" releases");
  PrintLine(line);
  return releases >= static_cast<std::uint32_t>(kTicksToWait) ? 0 : 1;
}

// 100 nops and a return: 101 instructions. Out of line, because GCC counts an
// asm statement as one instruction when it lays out short branches.
__attribute__((noinline)) void HundredNops() {
  asm volatile(
      ".rept 100\n\t"
      "nop\n\t"
      ".endr" ::
          : "memory");
}

void ReportInstructionCounter() {
  hil::stm32f4::InstructionCounter::Start();
  const std::uint32_t t0 = hil::stm32f4::InstructionCounter::Now();
  const std::uint32_t t1 = hil::stm32f4::InstructionCounter::Now();
  HundredNops();
  const std::uint32_t t2 = hil::stm32f4::InstructionCounter::Now();
  ConsoleLine line;
  line.Append("counter: empty ")
      .AppendUnsigned(t1 - t0)
      .Append(", call of 100 nops ")
      .AppendUnsigned(t2 - t1);
  PrintLine(line);
}

// "exit=N" on the command line makes the image end with status N, so the
// QEMU test can check that an image's status reaches the host.
int RequestedExitCode() {
  char command_line[96];
  double code = 0.0;
  if (!hil::stm32f4::semihosting::CommandLine(command_line, sizeof(command_line)) ||
      !hil::stm32f4::ParseDecimal(hil::stm32f4::FindArgument(command_line, "exit"), code)) {
    return 0;
  }
  return static_cast<int>(code);
}

}  // namespace

int main() {
  PrintLine(kChipLine);
  int failures = CheckEigen();
  failures += CheckTick();
  ReportInstructionCounter();
  return failures != 0 ? failures : RequestedExitCode();
}
