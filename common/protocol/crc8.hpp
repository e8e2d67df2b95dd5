// Copyright the hil_bench authors.
//
// CRC-8 SAE J1850 as used by AUTOSAR E2E profile 1 (AUTOSAR_SWS_CRCLibrary,
// Crc_CalculateCRC8): polynomial 0x1D, initial value 0xFF, final XOR 0xFF,
// no reflection. Check value over "123456789" is 0x4B.
//
// The 256-entry table is built at compile time; it lives in flash on the MCU.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>  // std::size_t

namespace hil::protocol {

inline constexpr uint8_t kCrc8Polynomial = 0x1D;
inline constexpr uint8_t kCrc8Init = 0xFF;
inline constexpr uint8_t kCrc8XorOut = 0xFF;

namespace internal {

constexpr std::array<uint8_t, 256> MakeCrc8Table() {
  std::array<uint8_t, 256> table = {};
  for (int i = 0; i < 256; ++i) {
    uint8_t crc = static_cast<uint8_t>(i);
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x80U) != 0 ? static_cast<uint8_t>((crc << 1) ^ kCrc8Polynomial)
                               : static_cast<uint8_t>(crc << 1);
    }
    table[static_cast<std::size_t>(i)] = crc;
  }
  return table;
}

inline constexpr std::array<uint8_t, 256> kCrc8Table = MakeCrc8Table();

}  // namespace internal

/// Feeds bytes into a running (not yet final-XORed) CRC register. Use it to
/// cover several non-contiguous pieces: start from kCrc8Init, feed each piece,
/// XOR kCrc8XorOut at the end (Crc8Finish).
constexpr uint8_t Crc8Update(uint8_t reg, const uint8_t* bytes, std::size_t length) {
  for (std::size_t i = 0; i < length; ++i) {
    reg = internal::kCrc8Table[static_cast<uint8_t>(reg ^ bytes[i])];
  }
  return reg;
}

constexpr uint8_t Crc8Finish(uint8_t reg) { return static_cast<uint8_t>(reg ^ kCrc8XorOut); }

/// CRC-8 SAE J1850 of one contiguous buffer.
constexpr uint8_t Crc8(const uint8_t* bytes, std::size_t length) {
  return Crc8Finish(Crc8Update(kCrc8Init, bytes, length));
}

}  // namespace hil::protocol
