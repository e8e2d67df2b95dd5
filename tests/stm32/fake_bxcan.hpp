// A fake bxCAN register block that plays the hardware's part through the
// driver's HardwareHook: the INRQ/INAK handshake, TX mailboxes taken and
// (optionally) sent, and a three-deep receive FIFO 0 with overrun (RFLM = 0:
// the newest frame overwrites the last one).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/protocol/can_frame.hpp"
#include "firmware/platform/stm32/bxcan_registers.hpp"

namespace hil::stm32f4::testing {

struct RawRxFrame {
  std::uint32_t rir;
  std::uint32_t rdtr;
  std::uint32_t rdlr;
  std::uint32_t rdhr;
};

class FakeBxCan {
 public:
  FakeBxCan() {
    regs.mcr = bxcan::kMcrResetValue;
    regs.msr = bxcan::kMsrResetValue;
    regs.tsr = bxcan::kTsrResetValue;
    regs.btr = bxcan::kBtrResetValue;
    regs.fmr = bxcan::kFmrResetValue;
    PublishFifo();
  }

  static void Hook(void* self) { static_cast<FakeBxCan*>(self)->Step(); }

  /// A standard data frame arriving from the bus into FIFO 0.
  void Deliver(std::uint16_t id, std::vector<std::uint8_t> bytes) {
    std::uint32_t lo = 0;
    std::uint32_t hi = 0;
    for (std::size_t i = 0; i < bytes.size() && i < 8; ++i) {
      (i < 4 ? lo : hi) |= static_cast<std::uint32_t>(bytes[i]) << (8 * (i % 4));
    }
    DeliverRaw({static_cast<std::uint32_t>(id) << bxcan::kIrStidShift,
                static_cast<std::uint32_t>(bytes.size()), lo, hi});
  }

  void DeliverRaw(const RawRxFrame& frame) {
    if (fifo_.size() == 3) {
      overrun_ = true;
      fifo_.back() = frame;
    } else {
      fifo_.push_back(frame);
    }
    full_ = fifo_.size() == 3;
    PublishFifo();
  }

  std::size_t pending() const { return fifo_.size(); }

  bxcan::CanRegisters regs{};
  bool acknowledges_init = true;  // INAK follows INRQ
  bool bus_idle = true;           // 11 recessive bits seen: INAK may clear
  bool bus_accepts = true;        // requested frames are sent at once
  std::vector<RawRxFrame> sent;   // TIR, TDTR, TDLR, TDHR of every frame sent

 private:
  void Step() {
    if (acknowledges_init) {
      if ((regs.mcr & bxcan::kMcrInrq) != 0) {
        regs.msr = regs.msr | bxcan::kMsrInak;
      } else if (bus_idle) {
        regs.msr = regs.msr & ~bxcan::kMsrInak;
      }
      const bool asleep = (regs.mcr & bxcan::kMcrSleep) != 0 && (regs.mcr & bxcan::kMcrInrq) == 0;
      regs.msr = asleep ? (regs.msr | bxcan::kMsrSlak) : (regs.msr & ~bxcan::kMsrSlak);
    }
    for (std::size_t m = 0; m < bxcan::kTxMailboxes; ++m) {
      auto& mb = regs.tx[m];
      if ((mb.tir & bxcan::kIrTxrq) == 0) continue;
      if (bus_accepts) {
        sent.push_back({mb.tir & ~bxcan::kIrTxrq, mb.tdtr, mb.tdlr, mb.tdhr});
        mb.tir = mb.tir & ~bxcan::kIrTxrq;
        regs.tsr =
            regs.tsr | (bxcan::kTsrTme0 << m) | ((bxcan::kTsrRqcp0 | bxcan::kTsrTxok0) << (8 * m));
      } else {
        regs.tsr = regs.tsr & ~(bxcan::kTsrTme0 << m);
      }
    }
    const std::uint32_t written = regs.rf0r;
    if (written != published_rf0r_) {  // the driver wrote RF0R
      if ((written & bxcan::kRfrFovr) != 0) overrun_ = false;
      if ((written & bxcan::kRfrFull) != 0) full_ = false;
      if ((written & bxcan::kRfrRfom) != 0 && !fifo_.empty()) fifo_.erase(fifo_.begin());
      PublishFifo();
    }
  }

  void PublishFifo() {
    if (!fifo_.empty()) {
      regs.rx[0].rir = fifo_.front().rir;
      regs.rx[0].rdtr = fifo_.front().rdtr;
      regs.rx[0].rdlr = fifo_.front().rdlr;
      regs.rx[0].rdhr = fifo_.front().rdhr;
    }
    published_rf0r_ = static_cast<std::uint32_t>(fifo_.size()) | (full_ ? bxcan::kRfrFull : 0U) |
                      (overrun_ ? bxcan::kRfrFovr : 0U);
    regs.rf0r = published_rf0r_;
  }

  std::vector<RawRxFrame> fifo_;
  bool overrun_ = false;
  bool full_ = false;
  std::uint32_t published_rf0r_ = 0;
};

}  // namespace hil::stm32f4::testing
