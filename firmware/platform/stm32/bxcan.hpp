// bxCAN driver for the STM32F405 (RM0090 chapter 32), polled, classic CAN
// with 11-bit identifiers: the protocol's frames (common/protocol/can_frame.hpp).
//
// The driver works on a CanRegisters reference: on the target the block at
// bxcan::kCan1Base, in host tests an ordinary instance that a fake fills in.
// Register-level choices, all in BxCanConfig:
//  - ABOM = 1: leave bus-off automatically after 128 × 11 recessive bits; the
//    task keeps running and sees bus-off through ReadErrorState() (counted).
//  - AWUM = 0: the driver never sleeps the controller, so no wake-up source.
//  - NART = 0: automatic retransmission on (a frame that lost arbitration or
//    hit an error is resent); set no_automatic_retransmission for
//    fire-and-forget commands where a late copy is worse than none.
//  - TXFP = 1: mailboxes leave in request order, not by identifier, so state
//    and command frames of one period keep their order.
//  - RFLM = 0: on FIFO overrun the newest frame overwrites the last one; the
//    control task wants the newest state. FOVR0 is reported and cleared.
// Clocks (RCC APB1ENR.CAN1EN) and pins (PB8/PB9 or PD0/PD1, AF9) are board
// bring-up, outside this driver.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "common/protocol/can_frame.hpp"
#include "firmware/platform/stm32/bxcan_registers.hpp"

namespace hil::stm32f4 {

/// Status values: 0 ok, 1..15 faults, 16.. notices (nothing is broken).
enum class BxCanStatus : std::uint8_t {
  kOk = 0,
  kEnterInitTimeout = 1,      ///< INAK never set after INRQ (no clock? held in reset?)
  kLeaveInitTimeout = 2,      ///< INAK never cleared: no 11 recessive bits on RX
  kBitTimingUnreachable = 3,  ///< no exact BRP × (1 + TS1 + TS2) split (in CiA's window)
  kInvalidFilterBank = 4,     ///< bank ≥ CAN2SB (not CAN1's) or ≥ 28
  kInvalidId = 5,             ///< identifier > 0x7FF
  kInvalidDlc = 6,            ///< dlc > 8
  kBusOff = 7,                ///< controller is bus-off: nothing can be sent
  kMailboxesFull = 16,        ///< all three TX mailboxes pending: frame not queued
  kFifoEmpty = 17,            ///< no frame in FIFO 0
  kFifoOverrun = 18,          ///< frame returned, but earlier frames were lost (FOVR0)
};

struct BxCanBitTiming {
  std::uint16_t prescaler;  ///< BRP + 1: tq = prescaler / f_APB1
  std::uint8_t seg1_tq;     ///< PROP_SEG + PHASE_SEG1 (1..16)
  std::uint8_t seg2_tq;     ///< PHASE_SEG2 (1..8)
  std::uint8_t sjw_tq;      ///< resynchronisation jump width (1..4)
};

/// The split of one bit into 1 + seg1 + seg2 time quanta (8..25) with the
/// sample point nearest `sample_point_permille`, preferring more quanta;
/// nullopt when clock_hz is not a multiple of bitrate × quanta.
constexpr std::optional<BxCanBitTiming> ComputeBitTiming(std::uint32_t clock_hz,
                                                         std::uint32_t bitrate_bps,
                                                         std::uint32_t sample_point_permille) {
  BxCanBitTiming best{0, 0, 0, 0};  // optional's assignment is not constexpr in C++17
  std::uint32_t best_error = ~0U;
  if (bitrate_bps == 0) return std::nullopt;
  for (std::uint32_t quanta = 25; quanta >= 8; --quanta) {
    if (clock_hz % (bitrate_bps * quanta) != 0) continue;
    const std::uint32_t prescaler = clock_hz / (bitrate_bps * quanta);
    if (prescaler < 1 || prescaler > 1024) continue;
    for (std::uint32_t seg2 = 1; seg2 <= 8; ++seg2) {
      const std::uint32_t seg1 = quanta - 1 - seg2;
      if (seg1 < 1 || seg1 > 16) continue;
      const std::uint32_t sample_permille = 1000 * (1 + seg1) / quanta;
      const std::uint32_t error = sample_permille > sample_point_permille
                                      ? sample_permille - sample_point_permille
                                      : sample_point_permille - sample_permille;
      if (error < best_error) {
        best_error = error;
        best = BxCanBitTiming{static_cast<std::uint16_t>(prescaler),
                              static_cast<std::uint8_t>(seg1), static_cast<std::uint8_t>(seg2),
                              static_cast<std::uint8_t>(seg2 < 4 ? seg2 : 4)};
      }
    }
  }
  if (best.prescaler == 0) return std::nullopt;
  return best;
}

/// CAN_BTR value for `t` (fields hold value - 1).
constexpr std::uint32_t EncodeBitTiming(const BxCanBitTiming& t) {
  return (static_cast<std::uint32_t>(t.prescaler - 1U) << bxcan::kBtrBrpShift) |
         (static_cast<std::uint32_t>(t.seg1_tq - 1U) << bxcan::kBtrTs1Shift) |
         (static_cast<std::uint32_t>(t.seg2_tq - 1U) << bxcan::kBtrTs2Shift) |
         (static_cast<std::uint32_t>(t.sjw_tq - 1U) << bxcan::kBtrSjwShift);
}

/// Bit rate `t` gives from `clock_hz` [bit/s] (exact when ComputeBitTiming found it).
constexpr std::uint32_t BitRateOf(const BxCanBitTiming& t, std::uint32_t clock_hz) {
  return clock_hz / (t.prescaler * (1U + t.seg1_tq + t.seg2_tq));
}

/// Sample point of `t` [permille of the bit, rounded down].
constexpr std::uint32_t SamplePointOf(const BxCanBitTiming& t) {
  return 1000U * (1U + t.seg1_tq) / (1U + t.seg1_tq + t.seg2_tq);
}

/// Sample points CiA 301 recommends [permille]: 87.5 % up to 800 kbit/s, 75-80 %
/// at 1 Mbit/s (a shorter bit leaves less of it for the propagation delay).
struct SamplePointWindow {
  std::uint32_t target;
  std::uint32_t min;
  std::uint32_t max;
};
constexpr SamplePointWindow CiaSamplePointWindow(std::uint32_t bitrate_bps) {
  return bitrate_bps > 800'000 ? SamplePointWindow{775, 750, 800}
                               : SamplePointWindow{875, 850, 900};
}

/// The split for exactly `bitrate_bps` from `clock_hz` with the sample point
/// nearest CiA's target; nullopt when the rate is not exact or the nearest
/// sample point lies outside CiA's window.
constexpr std::optional<BxCanBitTiming> ComputeCiaBitTiming(std::uint32_t clock_hz,
                                                            std::uint32_t bitrate_bps) {
  const SamplePointWindow window = CiaSamplePointWindow(bitrate_bps);
  const auto timing = ComputeBitTiming(clock_hz, bitrate_bps, window.target);
  if (!timing) return std::nullopt;
  const std::uint32_t sample = SamplePointOf(*timing);
  if (sample < window.min || sample > window.max) return std::nullopt;
  return timing;
}

// 1 Mbit/s from the F405's 42 MHz APB1: 3 × 14 tq, sample point 11/14 = 78.6 %;
// from the F205's 30 MHz: 2 × 15 tq, 12/15 = 80 %.
static_assert(ComputeCiaBitTiming(42'000'000, 1'000'000)->prescaler == 3);
static_assert(ComputeCiaBitTiming(42'000'000, 1'000'000)->seg1_tq == 10);
static_assert(ComputeCiaBitTiming(30'000'000, 1'000'000)->prescaler == 2);
// 800 kbit/s is not an integer number of quanta from 42 or 30 MHz.
static_assert(!ComputeCiaBitTiming(42'000'000, 800'000).has_value());

struct BxCanConfig {
  std::uint32_t apb1_clock_hz = 42'000'000;  // [Hz]
  std::uint32_t bitrate_bps = 1'000'000;     // [bit/s]
  /// 0: CiA's sample point for the bit rate (ComputeCiaBitTiming); else the
  /// split nearest this sample point [permille].
  std::uint32_t sample_point_permille = 0;
  bool automatic_bus_off_recovery = true;     // ABOM
  bool automatic_wakeup = false;              // AWUM
  bool no_automatic_retransmission = false;   // NART
  bool loopback = false;                      // LBKM: self-test without a bus
  bool silent = false;                        // SILM: listen only
  std::uint32_t mode_change_polls = 100'000;  // INAK handshake timeout [polls]
};

/// Last error code, CAN_ESR.LEC.
enum class BxCanLastError : std::uint8_t {
  kNone = 0,
  kStuff = 1,
  kForm = 2,
  kAcknowledgment = 3,
  kBitRecessive = 4,
  kBitDominant = 5,
  kCrc = 6,
  kSetBySoftware = 7,
};

struct BxCanErrorState {
  bool error_warning;  ///< EWGF: TEC or REC ≥ 96
  bool error_passive;  ///< EPVF: TEC or REC > 127
  bool bus_off;        ///< BOFF
  BxCanLastError last_error;
  std::uint8_t transmit_errors;  ///< TEC
  std::uint8_t receive_errors;   ///< REC
};

struct BxCanCounters {
  std::uint32_t tx_queued = 0;
  std::uint32_t tx_mailboxes_full = 0;
  std::uint32_t tx_refused_bus_off = 0;
  std::uint32_t rx_frames = 0;
  std::uint32_t rx_overruns = 0;      ///< FOVR0 seen (one or more frames lost each)
  std::uint32_t rx_dropped = 0;       ///< extended or remote frames discarded
  std::uint32_t bus_off_entries = 0;  ///< transitions into bus-off seen by ReadErrorState()
};

class BxCan {
 public:
  /// Called after every register write the hardware answers asynchronously
  /// (INRQ/SLEEP, TXRQ, RFOM0) and on every poll of a handshake. nullptr on
  /// the target; a host fake uses it to play the hardware's part.
  using HardwareHook = void (*)(void* context);

  explicit BxCan(bxcan::CanRegisters& registers, HardwareHook hook = nullptr,
                 void* hook_context = nullptr)
      : regs_(registers), hook_(hook), hook_context_(hook_context) {}

  /// Enters initialisation mode, sets options and bit timing, leaves it.
  /// Filters are left as they are (reset: none active, nothing received).
  [[nodiscard]] BxCanStatus Init(const BxCanConfig& config);

  /// Bank `bank` as four exact 11-bit identifiers into FIFO 0 (16-bit list
  /// mode; repeat an id to use fewer). Data frames with standard ids only.
  [[nodiscard]] BxCanStatus SetStandardIdList(std::uint8_t bank,
                                              const std::array<std::uint16_t, 4>& ids);
  /// Bank `bank` accepts standard data frames with (id & mask) == (want & mask).
  /// mask 0 accepts every standard id.
  [[nodiscard]] BxCanStatus SetStandardIdMask(std::uint8_t bank, std::uint16_t id,
                                              std::uint16_t mask);

  /// Queues `frame` in the lowest empty mailbox. kMailboxesFull when all three
  /// are pending, kBusOff while bus-off.
  [[nodiscard]] BxCanStatus Transmit(const protocol::CanFrame& frame);

  /// Takes the oldest frame from FIFO 0 into `frame` (rx_timestamp_ns = 0: the
  /// caller stamps it with its clock). kFifoOverrun: `frame` is valid, but the
  /// FIFO lost frames before it. Extended and remote frames are discarded.
  [[nodiscard]] BxCanStatus Receive(protocol::CanFrame& frame);

  /// CAN_ESR decoded; counts entries into bus-off between calls.
  BxCanErrorState ReadErrorState();

  const BxCanCounters& counters() const { return counters_; }

  /// Frames waiting in FIFO 0 (0..3).
  std::uint32_t FramesPending() const { return regs_.rf0r & bxcan::kRfrFmpMask; }

  /// CAN_ESR.LEC as last read (no side effect).
  BxCanLastError last_error() const {
    return static_cast<BxCanLastError>((regs_.esr & bxcan::kEsrLecMask) >> bxcan::kEsrLecShift);
  }

 private:
  void HardwareStep() {
    if (hook_ != nullptr) hook_(hook_context_);
  }
  bool WaitForInak(bool set, std::uint32_t polls);
  BxCanStatus ConfigureFilter(std::uint8_t bank, bool list_mode, std::uint32_t fr1,
                              std::uint32_t fr2);

  bxcan::CanRegisters& regs_;
  HardwareHook hook_;
  void* hook_context_;
  BxCanCounters counters_{};
  bool was_bus_off_ = false;
};

}  // namespace hil::stm32f4
