#include "firmware/platform/stm32/bxcan.hpp"

namespace hil::stm32f4 {
namespace {

using namespace bxcan;  // NOLINT: register bit names

constexpr std::uint32_t Bit(std::uint8_t bank) { return 1U << bank; }

// One 16-bit filter field for a standard data frame (RTR = 0, IDE = 0).
constexpr std::uint32_t StandardIdField(std::uint16_t id) {
  return static_cast<std::uint32_t>(id) << kFilter16StidShift;
}

std::uint32_t PackBytes(const std::array<std::uint8_t, 8>& data, std::size_t first) {
  return static_cast<std::uint32_t>(data[first]) |
         static_cast<std::uint32_t>(data[first + 1]) << 8 |
         static_cast<std::uint32_t>(data[first + 2]) << 16 |
         static_cast<std::uint32_t>(data[first + 3]) << 24;
}

void UnpackBytes(std::uint32_t word, std::array<std::uint8_t, 8>& data, std::size_t first) {
  for (std::size_t i = 0; i < 4; ++i) {
    data[first + i] = static_cast<std::uint8_t>(word >> (8 * i));
  }
}

}  // namespace

bool BxCan::WaitForInak(bool set, std::uint32_t polls) {
  for (std::uint32_t i = 0; i <= polls; ++i) {
    if (((regs_.msr & kMsrInak) != 0) == set) return true;
    HardwareStep();
  }
  return false;
}

BxCanStatus BxCan::Init(const BxCanConfig& config) {
  const auto timing = config.sample_point_permille == 0
                          ? ComputeCiaBitTiming(config.apb1_clock_hz, config.bitrate_bps)
                          : ComputeBitTiming(config.apb1_clock_hz, config.bitrate_bps,
                                             config.sample_point_permille);
  if (!timing) return BxCanStatus::kBitTimingUnreachable;

  // Out of sleep (the reset state) into initialisation mode (RM0090 32.4.1).
  regs_.mcr = (regs_.mcr & ~kMcrSleep) | kMcrInrq;
  HardwareStep();
  if (!WaitForInak(true, config.mode_change_polls)) return BxCanStatus::kEnterInitTimeout;

  std::uint32_t mcr = kMcrInrq | kMcrDbf | kMcrTxfp;
  if (config.automatic_bus_off_recovery) mcr |= kMcrAbom;
  if (config.automatic_wakeup) mcr |= kMcrAwum;
  if (config.no_automatic_retransmission) mcr |= kMcrNart;
  regs_.mcr = mcr;

  std::uint32_t btr = EncodeBitTiming(*timing);
  if (config.loopback) btr |= kBtrLbkm;
  if (config.silent) btr |= kBtrSilm;
  regs_.btr = btr;

  // To normal mode: hardware clears INAK after 11 recessive bits on CANRX.
  regs_.mcr = mcr & ~kMcrInrq;
  HardwareStep();
  if (!WaitForInak(false, config.mode_change_polls)) return BxCanStatus::kLeaveInitTimeout;
  was_bus_off_ = false;
  return BxCanStatus::kOk;
}

BxCanStatus BxCan::ConfigureFilter(std::uint8_t bank, bool list_mode, std::uint32_t fr1,
                                   std::uint32_t fr2) {
  const std::uint32_t can1_banks = (regs_.fmr & kFmrCan2sbMask) >> kFmrCan2sbShift;
  if (bank >= kFilterBanks || bank >= can1_banks) return BxCanStatus::kInvalidFilterBank;
  // RM0090 32.7.4: banks are changed only with FINIT set and the bank inactive.
  regs_.fmr = regs_.fmr | kFmrFinit;
  regs_.fa1r = regs_.fa1r & ~Bit(bank);
  regs_.fs1r = regs_.fs1r & ~Bit(bank);    // dual 16-bit scale
  regs_.ffa1r = regs_.ffa1r & ~Bit(bank);  // FIFO 0
  regs_.fm1r = list_mode ? (regs_.fm1r | Bit(bank)) : (regs_.fm1r & ~Bit(bank));
  regs_.filter[bank].fr1 = fr1;
  regs_.filter[bank].fr2 = fr2;
  regs_.fa1r = regs_.fa1r | Bit(bank);
  regs_.fmr = regs_.fmr & ~kFmrFinit;
  return BxCanStatus::kOk;
}

BxCanStatus BxCan::SetStandardIdList(std::uint8_t bank, const std::array<std::uint16_t, 4>& ids) {
  for (const std::uint16_t id : ids) {
    if (id > protocol::kMaxStandardId) return BxCanStatus::kInvalidId;
  }
  // 16-bit list mode: FR1 holds ids 0 (bits 15:0) and 1 (31:16), FR2 ids 2, 3.
  return ConfigureFilter(bank, /*list_mode=*/true,
                         StandardIdField(ids[0]) | StandardIdField(ids[1]) << 16,
                         StandardIdField(ids[2]) | StandardIdField(ids[3]) << 16);
}

BxCanStatus BxCan::SetStandardIdMask(std::uint8_t bank, std::uint16_t id, std::uint16_t mask) {
  if (id > protocol::kMaxStandardId || mask > protocol::kMaxStandardId) {
    return BxCanStatus::kInvalidId;
  }
  // 16-bit mask mode: FR1 = mask (31:16) | id (15:0); RTR and IDE are always
  // compared (must be 0: standard data frames). FR2 repeats the pair.
  const std::uint32_t pair =
      (StandardIdField(mask) | kFilter16Rtr | kFilter16Ide) << 16 | StandardIdField(id);
  return ConfigureFilter(bank, /*list_mode=*/false, pair, pair);
}

BxCanStatus BxCan::Transmit(const protocol::CanFrame& frame) {
  if (frame.id > protocol::kMaxStandardId) return BxCanStatus::kInvalidId;
  if (frame.dlc > protocol::kMaxDlc) return BxCanStatus::kInvalidDlc;
  if ((regs_.esr & kEsrBoff) != 0) {
    ++counters_.tx_refused_bus_off;
    return BxCanStatus::kBusOff;
  }
  const std::uint32_t tsr = regs_.tsr;
  std::size_t mailbox = 0;
  while (mailbox < kTxMailboxes && (tsr & (kTsrTme0 << mailbox)) == 0) ++mailbox;
  if (mailbox == kTxMailboxes) {
    ++counters_.tx_mailboxes_full;
    return BxCanStatus::kMailboxesFull;
  }
  TxMailbox& mb = regs_.tx[mailbox];
  mb.tdtr = frame.dlc;
  mb.tdlr = PackBytes(frame.data, 0);
  mb.tdhr = PackBytes(frame.data, 4);
  mb.tir = frame.id << kIrStidShift | kIrTxrq;  // last: TXRQ hands it to hardware
  HardwareStep();
  ++counters_.tx_queued;
  return BxCanStatus::kOk;
}

BxCanStatus BxCan::Receive(protocol::CanFrame& frame) {
  // At most three frames are pending; discarded ones are skipped. An overrun
  // seen on a skipped frame is reported with the next frame returned.
  bool lost_frames = false;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const std::uint32_t rf0r = regs_.rf0r;
    if ((rf0r & kRfrFmpMask) == 0) return BxCanStatus::kFifoEmpty;
    const RxFifoMailbox& mb = regs_.rx[0];
    const std::uint32_t rir = mb.rir;
    const std::uint32_t rdtr = mb.rdtr;
    const std::uint32_t rdlr = mb.rdlr;
    const std::uint32_t rdhr = mb.rdhr;
    const bool overrun = (rf0r & kRfrFovr) != 0;
    // FULL0/FOVR0 are write-1-to-clear: write only what was seen, plus RFOM0.
    regs_.rf0r = kRfrRfom | (rf0r & (kRfrFull | kRfrFovr));
    HardwareStep();
    if (overrun) ++counters_.rx_overruns;
    lost_frames = lost_frames || overrun;
    if ((rir & (kIrIde | kIrRtr)) != 0) {
      ++counters_.rx_dropped;
      continue;
    }
    frame.id = rir >> kIrStidShift;
    const std::uint32_t dlc = rdtr & kDtrDlcMask;  // 9..15 mean 8 bytes
    frame.dlc = static_cast<std::uint8_t>(dlc > protocol::kMaxDlc ? protocol::kMaxDlc : dlc);
    UnpackBytes(rdlr, frame.data, 0);
    UnpackBytes(rdhr, frame.data, 4);
    frame.rx_timestamp_ns = 0;
    ++counters_.rx_frames;
    return lost_frames ? BxCanStatus::kFifoOverrun : BxCanStatus::kOk;
  }
  return BxCanStatus::kFifoEmpty;
}

BxCanErrorState BxCan::ReadErrorState() {
  const std::uint32_t esr = regs_.esr;
  BxCanErrorState state{};
  state.error_warning = (esr & kEsrEwgf) != 0;
  state.error_passive = (esr & kEsrEpvf) != 0;
  state.bus_off = (esr & kEsrBoff) != 0;
  state.last_error = static_cast<BxCanLastError>((esr & kEsrLecMask) >> kEsrLecShift);
  state.transmit_errors = static_cast<std::uint8_t>(esr >> kEsrTecShift);
  state.receive_errors = static_cast<std::uint8_t>(esr >> kEsrRecShift);
  if (state.bus_off && !was_bus_off_) ++counters_.bus_off_entries;
  was_bus_off_ = state.bus_off;
  return state;
}

}  // namespace hil::stm32f4
