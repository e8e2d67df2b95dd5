// ARM semihosting (ARM IHI 0083, "Semihosting for AArch32 and AArch64"):
// console output and exit status for images run under QEMU
// (-semihosting-config enable=on,target=native) or a debugger.
//
// On real hardware without a debugger attached `bkpt 0xAB` is a HardFault, so
// production images must not call these; the on-target test images do.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hil::stm32f4::semihosting {

/// Writes a NUL-terminated string to the host console (SYS_WRITE0).
void WriteString(const char* text);

/// Writes `size` bytes to the host console (SYS_WRITE to the :tt handle).
void Write(const char* data, std::size_t size);

/// Copies the image's command line (QEMU: the `arg=` items of
/// -semihosting-config, space-separated) into `buffer`, NUL-terminated.
/// Returns false when the host provides none or it does not fit.
bool CommandLine(char* buffer, std::size_t size);

/// Opens the host file `path` for reading (SYS_OPEN, mode "rb"): its
/// handle, or -1.
std::int32_t OpenForReading(const char* path);

/// Reads up to `size` bytes of an open file (SYS_READ): the bytes read, 0 at
/// its end, -1 on an error.
std::int32_t Read(std::int32_t handle, char* buffer, std::size_t size);

/// Closes a file opened by OpenForReading (SYS_CLOSE).
void Close(std::int32_t handle);

/// Ends the emulation with `code` as the host process's exit status
/// (SYS_EXIT_EXTENDED with ADP_Stopped_ApplicationExit; QEMU passes the
/// sub-code through, so `tools/run-qemu` sees the image's main() result).
[[noreturn]] void Exit(int code);

}  // namespace hil::stm32f4::semihosting
