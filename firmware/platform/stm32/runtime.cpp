// C and C++ run-time support for the bare-metal images: static constructors,
// the exit path, fault reporting and the few library hooks a freestanding
// image needs. Deliberately absent: _sbrk (no heap, so malloc cannot link)
// and operator new. See docs/mcu.md.
#include <cstddef>
#include <cstdint>

#include "firmware/platform/stm32/console.hpp"
#include "firmware/platform/stm32/semihosting.hpp"
#include "firmware/platform/stm32/stack_usage.hpp"

namespace {

using InitFunction = void (*)();
// Exit status for a fault: 128 + exception number, as a shell reports a signal.
constexpr int kFaultExitBase = 128;
constexpr int kAbortExitCode = 134;  // 128 + SIGABRT

struct ScbRegisters {
  volatile std::uint32_t icsr;  // 0xE000ED04
  volatile std::uint32_t vtor;  // 0xE000ED08
};
ScbRegisters& Scb() { return *reinterpret_cast<ScbRegisters*>(0xE000ED04); }
volatile std::uint32_t& Cfsr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED28); }
volatile std::uint32_t& Hfsr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000ED2C); }

std::uint32_t CurrentException() {
  std::uint32_t ipsr;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  return ipsr & 0x1FFU;
}

[[noreturn]] void Fail(const char* what, int code) {
  hil::stm32f4::ConsoleLine line;
  line.Append("[hil] ").Append(what);
  hil::stm32f4::PrintLine(line);
  hil::stm32f4::semihosting::Exit(code);
}

}  // namespace

extern "C" {

extern InitFunction __preinit_array_start[];  // NOLINT: linker script symbols
extern InitFunction __preinit_array_end[];
extern InitFunction __init_array_start[];
extern InitFunction __init_array_end[];
extern const std::uint32_t __isr_vector_start[];

// Called by Reset_Handler after .data/.bss are set up and before main().
void hil_stm32_init_runtime() {
  Scb().vtor = reinterpret_cast<std::uintptr_t>(__isr_vector_start);
  for (InitFunction* f = __preinit_array_start; f != __preinit_array_end; ++f) (*f)();
  for (InitFunction* f = __init_array_start; f != __init_array_end; ++f) (*f)();
}

// Called by Reset_Handler with main()'s result: reports the stack high-water
// mark (tools/size-report reads this line) and ends the run.
[[noreturn]] void hil_stm32_exit(int code) {
  hil::stm32f4::ConsoleLine line;
  line.Append("[hil] stack high-water: ")
      .AppendUnsigned(hil::stm32f4::StackHighWaterBytes())
      .Append(" of ")
      .AppendUnsigned(hil::stm32f4::StackSizeBytes())
      .Append(" bytes; exit ")
      .AppendInt(code);
  hil::stm32f4::PrintLine(line);
  hil::stm32f4::semihosting::Exit(code);
}

// Every exception without a handler of its own: report and stop, so a fault
// under QEMU ends the test with a status instead of hanging until timeout.
void hil_default_handler() {
  const std::uint32_t exception = CurrentException();
  hil::stm32f4::ConsoleLine line;
  line.Append("[hil] unhandled exception ")
      .AppendUnsigned(exception)
      .Append(" CFSR=")
      .AppendHex(Cfsr())
      .Append(" HFSR=")
      .AppendHex(Hfsr());
  hil::stm32f4::PrintLine(line);
  hil::stm32f4::semihosting::Exit(kFaultExitBase + static_cast<int>(exception));
}

// newlib's assert() and abort() would pull fprintf and raise(); ours print
// by semihosting.
[[noreturn]] void __assert_func(const char* file, int line_number, const char* function,
                                const char* expression) {
  hil::stm32f4::ConsoleLine line;
  line.Append("[hil] assertion failed: ").Append(expression).Append(" in ").Append(function);
  hil::stm32f4::PrintLine(line);
  line.Append("      at ").Append(file).Append(':').AppendInt(line_number);
  hil::stm32f4::PrintLine(line);
  hil::stm32f4::semihosting::Exit(kAbortExitCode);
}

[[noreturn]] void abort() { Fail("abort()", kAbortExitCode); }
[[noreturn]] void _exit(int code) { hil::stm32f4::semihosting::Exit(code); }

// C++ ABI hooks. Static objects' destructors never run (the image ends by
// semihosting exit, never by returning), so registration is a no-op.
void* __dso_handle = nullptr;
int __cxa_atexit(void (*)(void*), void*, void*) { return 0; }
[[noreturn]] void __cxa_pure_virtual() { Fail("pure virtual call", kAbortExitCode); }

}  // extern "C"

// Classes with virtual destructors reference operator delete from their
// deleting destructors even when nothing is ever heap-allocated. Defining it
// here keeps libstdc++'s version (which calls free) out of the image.
void operator delete(void*) noexcept { Fail("operator delete", kAbortExitCode); }
void operator delete(void*, std::size_t) noexcept { Fail("operator delete", kAbortExitCode); }
