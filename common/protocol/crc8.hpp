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

/// Slicing tables: kCrc8Slices[k][x] is the register after byte x followed by
/// k zero bytes (the table applied k + 1 times). CRC is linear over GF(2), so
/// a block of n <= 8 bytes b0..b(n-1) folds into the register as
///   reg' = S[n-1][reg ^ b0] ^ S[n-2][b1] ^ ... ^ S[0][b(n-1)]
/// with every lookup independent of the others: the per-byte dependency
/// chain of the classic loop (each lookup waits for the previous) is gone.
/// 2 KiB of constants, computed at compile time.
constexpr std::array<std::array<uint8_t, 256>, 8> MakeCrc8Slices() {
  std::array<std::array<uint8_t, 256>, 8> slices = {};
  slices[0] = kCrc8Table;
  for (std::size_t k = 1; k < 8; ++k) {
    for (std::size_t x = 0; x < 256; ++x) slices[k][x] = kCrc8Table[slices[k - 1][x]];
  }
  return slices;
}

inline constexpr std::array<std::array<uint8_t, 256>, 8> kCrc8Slices = MakeCrc8Slices();

}  // namespace internal

/// Folds N (1..8) bytes into the register in one step (see kCrc8Slices):
/// reg' = S[N-1][reg] ^ S[N-1][b0] ^ S[N-2][b1] ^ ... ^ S[0][b(N-1)], every
/// lookup independent of the others; N is known at compile time.
template <std::size_t N>
constexpr uint8_t Crc8FoldN(uint8_t reg, const uint8_t* bytes) {
  static_assert(N >= 1 && N <= 8, "one fold takes 1..8 bytes");
  const auto& s = internal::kCrc8Slices;
  unsigned f = s[N - 1][reg];
  for (std::size_t i = 0; i < N; ++i) f ^= s[N - 1 - i][bytes[i]];
  return static_cast<uint8_t>(f);
}

/// The classic byte-at-a-time update, for any length (tools, tests, short
/// frames); the periodic path folds 8-byte payloads with the slices
/// (E2eCrcOfWord in e2e.hpp).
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
