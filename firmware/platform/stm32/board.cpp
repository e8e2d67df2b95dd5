#include "firmware/platform/stm32/board.hpp"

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
constexpr std::uintptr_t kRccApb2Enr = 0x40023844;
constexpr std::uint32_t kGpioAEn = 1U << 0;
constexpr std::uint32_t kUsart1En = 1U << 4;
constexpr std::uintptr_t kGpioA = 0x40020000;
constexpr std::uint32_t kAfUsart1 = 7;

// Pin 8..15 of `port` to alternate function `af`.
void SetAlternateHigh(std::uintptr_t port, unsigned pin, std::uint32_t af) {
  Register(port + kModer) =
      (Register(port + kModer) & ~(0x3U << (2 * pin))) | (kModeAlternate << (2 * pin));
  const unsigned shift = 4 * (pin - 8);
  Register(port + kAfrh) = (Register(port + kAfrh) & ~(0xFU << shift)) | (af << shift);
}

}  // namespace

ClockState ConfigureBoardClocks() {
  return ConfigureClockTree(*reinterpret_cast<clock::RccRegisters*>(clock::kRccBase),
                            *reinterpret_cast<clock::FlashRegisters*>(clock::kFlashBase),
                            kBoardClockPlan);
}

void EnableCan1() {
  Register(kRccAhb1Enr) |= kGpioBEn;
  Register(kRccApb1Enr) |= kCan1En;
  for (const unsigned pin : {8U, 9U}) SetAlternateHigh(kGpioB, pin, kAfCan1);
}

void EnableUsart1() {
  Register(kRccAhb1Enr) |= kGpioAEn;
  Register(kRccApb2Enr) |= kUsart1En;
  for (const unsigned pin : {9U, 10U}) SetAlternateHigh(kGpioA, pin, kAfUsart1);
}

}  // namespace hil::stm32f4
