// bxCAN register block of the STM32F405 (RM0090 rev 19, section 32.9,
// "bxCAN registers", register map table 184). CAN1 at 0x40006400, CAN2 at
// 0x40006800; the filter registers (0x200..) exist in CAN1's block only and
// are shared by both controllers (banks 0..CAN2SB-1 for CAN1).
//
// A plain struct of volatile words, so a host test can pass an ordinary
// instance as a fake register block.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hil::stm32f4::bxcan {

struct TxMailbox {
  volatile std::uint32_t tir;   // identifier; bit 0 TXRQ starts transmission
  volatile std::uint32_t tdtr;  // DLC, time stamp
  volatile std::uint32_t tdlr;  // data bytes 0..3 (byte 0 in bits 7:0)
  volatile std::uint32_t tdhr;  // data bytes 4..7
};

struct RxFifoMailbox {
  volatile std::uint32_t rir;   // identifier, IDE, RTR
  volatile std::uint32_t rdtr;  // DLC, filter match index, time stamp
  volatile std::uint32_t rdlr;
  volatile std::uint32_t rdhr;
};

struct FilterBank {
  volatile std::uint32_t fr1;
  volatile std::uint32_t fr2;
};

inline constexpr std::size_t kFilterBanks = 28;
inline constexpr std::size_t kTxMailboxes = 3;

struct CanRegisters {
  volatile std::uint32_t mcr;       // 0x000 master control
  volatile std::uint32_t msr;       // 0x004 master status
  volatile std::uint32_t tsr;       // 0x008 transmit status
  volatile std::uint32_t rf0r;      // 0x00C receive FIFO 0
  volatile std::uint32_t rf1r;      // 0x010 receive FIFO 1
  volatile std::uint32_t ier;       // 0x014 interrupt enable
  volatile std::uint32_t esr;       // 0x018 error status
  volatile std::uint32_t btr;       // 0x01C bit timing
  std::uint32_t reserved0[88];      // 0x020..0x17F
  TxMailbox tx[kTxMailboxes];       // 0x180..0x1AF
  RxFifoMailbox rx[2];              // 0x1B0..0x1CF (FIFO 0, FIFO 1)
  std::uint32_t reserved1[12];      // 0x1D0..0x1FF
  volatile std::uint32_t fmr;       // 0x200 filter master
  volatile std::uint32_t fm1r;      // 0x204 filter mode: 0 mask, 1 list
  std::uint32_t reserved2;          // 0x208
  volatile std::uint32_t fs1r;      // 0x20C filter scale: 0 dual 16-bit, 1 single 32-bit
  std::uint32_t reserved3;          // 0x210
  volatile std::uint32_t ffa1r;     // 0x214 filter FIFO assignment: 0 FIFO 0
  std::uint32_t reserved4;          // 0x218
  volatile std::uint32_t fa1r;      // 0x21C filter activation
  std::uint32_t reserved5[8];       // 0x220..0x23F
  FilterBank filter[kFilterBanks];  // 0x240..0x31F
};

static_assert(offsetof(CanRegisters, btr) == 0x01C);
static_assert(offsetof(CanRegisters, tx) == 0x180);
static_assert(offsetof(CanRegisters, rx) == 0x1B0);
static_assert(offsetof(CanRegisters, fmr) == 0x200);
static_assert(offsetof(CanRegisters, fs1r) == 0x20C);
static_assert(offsetof(CanRegisters, fa1r) == 0x21C);
static_assert(offsetof(CanRegisters, filter) == 0x240);
static_assert(sizeof(CanRegisters) == 0x320);

inline constexpr std::uintptr_t kCan1Base = 0x40006400;
inline constexpr std::uintptr_t kCan2Base = 0x40006800;

// Reset values (RM0090 section 32.9.2 ff.), for fakes and for re-init.
inline constexpr std::uint32_t kMcrResetValue = 0x00010002;  // DBF, SLEEP
inline constexpr std::uint32_t kMsrResetValue = 0x00000C02;  // SAMP, RX, SLAK
inline constexpr std::uint32_t kTsrResetValue = 0x1C000000;  // TME0..2
inline constexpr std::uint32_t kBtrResetValue = 0x01230000;
inline constexpr std::uint32_t kFmrResetValue = 0x2A1C0E01;  // CAN2SB = 14, FINIT

// CAN_MCR
inline constexpr std::uint32_t kMcrInrq = 1U << 0;
inline constexpr std::uint32_t kMcrSleep = 1U << 1;
inline constexpr std::uint32_t kMcrTxfp = 1U << 2;  // TX order: 1 chronological, 0 by id
inline constexpr std::uint32_t kMcrRflm = 1U << 3;  // 1: FIFO locked on overrun (new frame lost)
inline constexpr std::uint32_t kMcrNart = 1U << 4;
inline constexpr std::uint32_t kMcrAwum = 1U << 5;
inline constexpr std::uint32_t kMcrAbom = 1U << 6;
inline constexpr std::uint32_t kMcrTtcm = 1U << 7;
inline constexpr std::uint32_t kMcrSoftwareReset = 1U << 15;  // software master reset
inline constexpr std::uint32_t kMcrDbf = 1U << 16;            // freeze during debug
// CAN_MSR
inline constexpr std::uint32_t kMsrInak = 1U << 0;
inline constexpr std::uint32_t kMsrSlak = 1U << 1;
inline constexpr std::uint32_t kMsrErri = 1U << 2;  // rc_w1
// CAN_TSR
inline constexpr std::uint32_t kTsrRqcp0 = 1U << 0;  // rc_w1, per mailbox at +8·n
inline constexpr std::uint32_t kTsrTxok0 = 1U << 1;
inline constexpr std::uint32_t kTsrAbrq0 = 1U << 7;
inline constexpr unsigned kTsrCodeShift = 24;
inline constexpr std::uint32_t kTsrTme0 = 1U << 26;
inline constexpr std::uint32_t kTsrTme1 = 1U << 27;
inline constexpr std::uint32_t kTsrTme2 = 1U << 28;
inline constexpr std::uint32_t kTsrTmeAll = kTsrTme0 | kTsrTme1 | kTsrTme2;
// CAN_RFxR
inline constexpr std::uint32_t kRfrFmpMask = 0x3;   // frames pending (0..3)
inline constexpr std::uint32_t kRfrFull = 1U << 3;  // rc_w1
inline constexpr std::uint32_t kRfrFovr = 1U << 4;  // rc_w1: a frame was lost
inline constexpr std::uint32_t kRfrRfom = 1U << 5;  // set to release the output mailbox
// CAN_IER
inline constexpr std::uint32_t kIerTmeie = 1U << 0;
inline constexpr std::uint32_t kIerFmpie0 = 1U << 1;
inline constexpr std::uint32_t kIerFovie0 = 1U << 3;
inline constexpr std::uint32_t kIerEwgie = 1U << 8;
inline constexpr std::uint32_t kIerEpvie = 1U << 9;
inline constexpr std::uint32_t kIerBofie = 1U << 10;
inline constexpr std::uint32_t kIerLecie = 1U << 11;
inline constexpr std::uint32_t kIerErrie = 1U << 15;
// CAN_ESR
inline constexpr std::uint32_t kEsrEwgf = 1U << 0;  // TEC or REC ≥ 96
inline constexpr std::uint32_t kEsrEpvf = 1U << 1;  // TEC or REC > 127
inline constexpr std::uint32_t kEsrBoff = 1U << 2;  // TEC > 255: bus-off
inline constexpr unsigned kEsrLecShift = 4;
inline constexpr std::uint32_t kEsrLecMask = 0x7U << kEsrLecShift;
inline constexpr unsigned kEsrTecShift = 16;
inline constexpr unsigned kEsrRecShift = 24;
// CAN_BTR
inline constexpr unsigned kBtrBrpShift = 0;   // BRP[9:0] = prescaler - 1
inline constexpr unsigned kBtrTs1Shift = 16;  // TS1[19:16] = tq - 1
inline constexpr unsigned kBtrTs2Shift = 20;  // TS2[22:20] = tq - 1
inline constexpr unsigned kBtrSjwShift = 24;  // SJW[25:24] = tq - 1
inline constexpr std::uint32_t kBtrLbkm = 1U << 30;
inline constexpr std::uint32_t kBtrSilm = 1U << 31;
// CAN_TIxR / CAN_RIxR
inline constexpr std::uint32_t kIrTxrq = 1U << 0;
inline constexpr std::uint32_t kIrRtr = 1U << 1;
inline constexpr std::uint32_t kIrIde = 1U << 2;
inline constexpr unsigned kIrStidShift = 21;
// CAN_TDTxR / CAN_RDTxR
inline constexpr std::uint32_t kDtrDlcMask = 0xF;
inline constexpr unsigned kRdtrFmiShift = 8;
// CAN_FMR
inline constexpr std::uint32_t kFmrFinit = 1U << 0;
inline constexpr unsigned kFmrCan2sbShift = 8;
inline constexpr std::uint32_t kFmrCan2sbMask = 0x3FU << kFmrCan2sbShift;
// 16-bit filter field (RM0090 figure 342): STID[10:0] in 15:5, RTR 4, IDE 3.
inline constexpr unsigned kFilter16StidShift = 5;
inline constexpr std::uint32_t kFilter16Rtr = 1U << 4;
inline constexpr std::uint32_t kFilter16Ide = 1U << 3;

}  // namespace hil::stm32f4::bxcan
