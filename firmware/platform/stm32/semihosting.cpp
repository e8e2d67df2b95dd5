#include "firmware/platform/stm32/semihosting.hpp"

namespace hil::stm32f4::semihosting {
namespace {

// Operation numbers (IHI 0083 section 6).
constexpr std::uint32_t kSysOpen = 0x01;
constexpr std::uint32_t kSysClose = 0x02;
constexpr std::uint32_t kSysWrite0 = 0x04;
constexpr std::uint32_t kSysWrite = 0x05;
constexpr std::uint32_t kSysRead = 0x06;
constexpr std::uint32_t kSysGetCmdline = 0x15;
constexpr std::uint32_t kSysExit = 0x18;
constexpr std::uint32_t kSysExitExtended = 0x20;
// Reason codes for SYS_EXIT (IHI 0083 table 6-5).
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;
constexpr std::uint32_t kAdpStoppedRunTimeErrorUnknown = 0x20023;
constexpr std::uint32_t kOpenModeWrite = 4;       // fopen "w"
constexpr std::uint32_t kOpenModeReadBinary = 1;  // fopen "rb"

std::int32_t Call(std::uint32_t op, const void* argument) {
  std::int32_t result;
  asm volatile(
      "mov r0, %1\n\t"
      "mov r1, %2\n\t"
      "bkpt 0xAB\n\t"
      "mov %0, r0"
      : "=r"(result)
      : "r"(op), "r"(argument)
      : "r0", "r1", "memory");
  return result;
}

// ":tt" opened for writing is the host's stdout. Opened on first use.
std::int32_t StdoutHandle() {
  static std::int32_t handle = -1;
  if (handle < 0) {
    static const char kName[] = ":tt";
    const std::uint32_t block[3] = {reinterpret_cast<std::uintptr_t>(kName), kOpenModeWrite,
                                    sizeof(kName) - 1};
    handle = Call(kSysOpen, block);
  }
  return handle;
}

}  // namespace

void WriteString(const char* text) { Call(kSysWrite0, text); }

void Write(const char* data, std::size_t size) {
  const std::int32_t handle = StdoutHandle();
  if (handle < 0) return;
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle),
                                  reinterpret_cast<std::uintptr_t>(data),
                                  static_cast<std::uint32_t>(size)};
  Call(kSysWrite, block);
}

std::int32_t OpenForReading(const char* path) {
  std::uint32_t length = 0;
  while (path[length] != '\0') ++length;
  const std::uint32_t block[3] = {reinterpret_cast<std::uintptr_t>(path), kOpenModeReadBinary,
                                  length};
  return Call(kSysOpen, block);
}

std::int32_t Read(std::int32_t handle, char* buffer, std::size_t size) {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle),
                                  reinterpret_cast<std::uintptr_t>(buffer),
                                  static_cast<std::uint32_t>(size)};
  // SYS_READ returns the number of bytes NOT read (size: end of file).
  const std::int32_t left = Call(kSysRead, block);
  if (left < 0 || static_cast<std::size_t>(left) > size) return -1;
  return static_cast<std::int32_t>(size - static_cast<std::size_t>(left));
}

void Close(std::int32_t handle) {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(handle)};
  Call(kSysClose, block);
}

bool CommandLine(char* buffer, std::size_t size) {
  if (size == 0) return false;
  std::uint32_t block[2] = {reinterpret_cast<std::uintptr_t>(buffer),
                            static_cast<std::uint32_t>(size)};
  if (Call(kSysGetCmdline, block) != 0) {
    buffer[0] = '\0';
    return false;
  }
  return true;
}

void Exit(int code) {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(code)};
  Call(kSysExitExtended, block);
  // A host without SYS_EXIT_EXTENDED: the 32-bit SYS_EXIT carries only
  // success or failure.
  Call(kSysExit, reinterpret_cast<const void*>(static_cast<std::uintptr_t>(
                     code == 0 ? kAdpStoppedApplicationExit : kAdpStoppedRunTimeErrorUnknown)));
  for (;;) {
    asm volatile("bkpt 0");
  }
}

}  // namespace hil::stm32f4::semihosting
