#include "firmware/platform/stm32f4/board.hpp"

#include <initializer_list>

namespace hil::stm32f4 {
namespace {

volatile std::uint32_t& Register(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

constexpr std::uintptr_t kRccAhb1Enr = 0x40023830;
constexpr std::uintptr_t kRccApb1Enr = 0x40023840;
constexpr std::uint32_t kGpioBEn = 1U << 1;
constexpr std::uint32_t kCan1En = 1U << 25;
constexpr std::uintptr_t kGpioB = 0x40020400;
constexpr std::uintptr_t kModer = 0x00;
constexpr std::uintptr_t kAfrh = 0x24;
constexpr std::uint32_t kModeAlternate = 0x2;
constexpr std::uint32_t kAfCan1 = 9;

}  // namespace

void EnableCan1() {
  Register(kRccAhb1Enr) |= kGpioBEn;
  Register(kRccApb1Enr) |= kCan1En;
  for (const unsigned pin : {8U, 9U}) {
    Register(kGpioB + kModer) =
        (Register(kGpioB + kModer) & ~(0x3U << (2 * pin))) | (kModeAlternate << (2 * pin));
    const unsigned shift = 4 * (pin - 8);
    Register(kGpioB + kAfrh) = (Register(kGpioB + kAfrh) & ~(0xFU << shift)) | (kAfCan1 << shift);
  }
}

}  // namespace hil::stm32f4
