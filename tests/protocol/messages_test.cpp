// Encode/decode of every message: layout, quantization, saturation, rejects.
#include "common/protocol/messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace hil::protocol {
namespace {

constexpr double kPosLsb = 1e-6;     // [rad]
constexpr double kVelLsb = 1e-4;     // [rad/s]
constexpr double kTorqueLsb = 1e-6;  // [N·m]

uint64_t Bits(double x) {
  uint64_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

TEST(StateMsgTest, EncodesTheDocumentedLayout) {
  // position 1e-6 rad * 0x0123456 = raw 0x0123456, velocity raw -2 = 0xFFFFFE.
  const StateMsg msg{0x0123456 * kPosLsb, -2 * kVelLsb, 5};
  CanFrame frame;
  ASSERT_EQ(Encode(msg, 3, frame), EncodeStatus::kOk);
  EXPECT_EQ(frame.id, 0x013U);
  EXPECT_EQ(frame.dlc, 8);
  // bits 8..11 counter 5, bits 12..39 = 0x0123456, bits 40..63 = 0xFFFFFE
  EXPECT_EQ(frame.data[1], 0x65);  // low nibble counter, high nibble = position bits 0..3 (6)
  EXPECT_EQ(frame.data[2], 0x45);
  EXPECT_EQ(frame.data[3], 0x23);
  EXPECT_EQ(frame.data[4], 0x01);
  EXPECT_EQ(frame.data[5], 0xFE);
  EXPECT_EQ(frame.data[6], 0xFF);
  EXPECT_EQ(frame.data[7], 0xFF);
  EXPECT_EQ(frame.data[0], E2eCrc(kStateDataId, frame));
}

TEST(StateMsgTest, RoundTripErrorIsAtMostHalfAnLsb) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> pos(-134.0, 134.0);
  std::uniform_real_distribution<double> vel(-838.0, 838.0);
  for (int i = 0; i < 20000; ++i) {
    const StateMsg in{pos(rng), vel(rng), static_cast<uint8_t>(i & 15)};
    CanFrame frame;
    ASSERT_EQ(Encode(in, 0, frame), EncodeStatus::kOk);
    StateMsg out;
    ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
    EXPECT_LE(std::fabs(out.position_rad - in.position_rad), kPosLsb / 2 * (1 + 1e-9));
    EXPECT_LE(std::fabs(out.velocity_rad_s - in.velocity_rad_s), kVelLsb / 2 * (1 + 1e-9));
    EXPECT_EQ(out.counter, in.counter);
  }
}

TEST(StateMsgTest, QuantizeIsBitIdenticalToEncodeThenDecode) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> pos(-140.0, 140.0);  // includes saturation
  std::uniform_real_distribution<double> vel(-900.0, 900.0);
  for (int i = 0; i < 20000; ++i) {
    const StateMsg in{pos(rng), vel(rng), static_cast<uint8_t>(i)};
    CanFrame frame;
    const EncodeStatus encoded = Encode(in, 0, frame);
    StateMsg via_bus;
    ASSERT_EQ(Decode(frame, via_bus), DecodeStatus::kOk);
    EncodeStatus quantized_status = EncodeStatus::kOk;
    const StateMsg q = Quantize(in, &quantized_status);
    EXPECT_EQ(Bits(q.position_rad), Bits(via_bus.position_rad));
    EXPECT_EQ(Bits(q.velocity_rad_s), Bits(via_bus.velocity_rad_s));
    EXPECT_EQ(q.counter, via_bus.counter);
    EXPECT_EQ(quantized_status, encoded);
  }
}

TEST(StateMsgTest, DecodeIsExactDivisionOfTheRawValue) {
  CanFrame frame;
  ASSERT_EQ(Encode(StateMsg{0.1, 0.3, 0}, 0, frame), EncodeStatus::kOk);
  StateMsg out;
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(Bits(out.position_rad), Bits(100000.0 / 1e6));
  EXPECT_EQ(Bits(out.velocity_rad_s), Bits(3000.0 / 1e4));
}

TEST(StateMsgTest, RoundsToNearest) {
  EXPECT_EQ(Quantize(StateMsg{2.4e-6, 0, 0}).position_rad, 2e-6);
  EXPECT_EQ(Quantize(StateMsg{2.6e-6, 0, 0}).position_rad, 3e-6);
  EXPECT_EQ(Quantize(StateMsg{-2.6e-6, 0, 0}).position_rad, -3e-6);
  EXPECT_EQ(Quantize(StateMsg{0, -1.6e-4, 0}).velocity_rad_s, -2e-4);
  EXPECT_EQ(Quantize(StateMsg{0, 1.4e-4, 0}).velocity_rad_s, 1e-4);
}

TEST(ToRawTest, RoundingIsStdRoundOnTiesNeighboursAndRandomValues) {
  std::vector<double> xs = {0.5, -0.5, 1.5, -1.5, 2.5, -2.5, 0.49999999999999994,
                            -0.49999999999999994, 4503599627370495.5, -4503599627370495.5,
                            4503599627370496.0, 9007199254740993.0, 1e300, -1e300, 0.0, -0.0};
  std::mt19937_64 rng(20);
  std::uniform_real_distribution<double> wide(-3e9, 3e9);
  std::uniform_int_distribution<int64_t> ties(-3'000'000'000, 3'000'000'000);
  for (int i = 0; i < 100000; ++i) {
    xs.push_back(wide(rng));
    xs.push_back(static_cast<double>(ties(rng)) + 0.5);
    xs.push_back(std::nextafter(static_cast<double>(ties(rng)) + 0.5, 0.0));
  }
  for (const double x : xs) {
    const double want = std::round(x);
    const double got = math::RoundHalfAway(x);
    ASSERT_EQ(got, want) << std::hexfloat << x;  // equal up to the sign of a zero
    const internal::Raw raw = internal::ToRaw(x, 1.0, kTorqueRawMin, kTorqueRawMax);
    const int64_t clamped = want < static_cast<double>(kTorqueRawMin)   ? kTorqueRawMin
                            : want > static_cast<double>(kTorqueRawMax) ? kTorqueRawMax
                                                                        : static_cast<int64_t>(want);
    ASSERT_EQ(raw.value, clamped) << std::hexfloat << x;
  }
}

TEST(StateMsgTest, OutOfRangeSaturatesAndSaysSo) {
  CanFrame frame;
  EXPECT_EQ(Encode(StateMsg{200.0, 0.0, 0}, 0, frame), EncodeStatus::kSaturated);
  StateMsg out;
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.position_rad, 134217727 / 1e6);

  EXPECT_EQ(Encode(StateMsg{0.0, -1e4, 0}, 0, frame), EncodeStatus::kSaturated);
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.velocity_rad_s, -8388607 / 1e4) << "symmetric: the lowest raw is NotAvailable";

  // The largest representable values themselves are not saturated.
  EXPECT_EQ(Encode(StateMsg{134.217727, -838.8607, 0}, 0, frame), EncodeStatus::kOk);
  EXPECT_EQ(Encode(StateMsg{-134.217727, 838.8607, 0}, 0, frame), EncodeStatus::kOk);
  EXPECT_EQ(Encode(StateMsg{-134.217728, 0, 0}, 0, frame), EncodeStatus::kSaturated);
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.position_rad, -134217727 / 1e6) << "a reading never becomes NotAvailable";
}

TEST(StateMsgTest, NonFiniteIsSentAsNotAvailableAndFlagged) {
  CanFrame frame;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Encode(StateMsg{nan, 1.0, 0}, 0, frame), EncodeStatus::kNotFinite);
  StateMsg out;
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_TRUE(std::isnan(out.position_rad)) << "NotAvailable decodes to NaN";
  EXPECT_EQ(out.velocity_rad_s, 1.0);
  StateRawMsg raw;
  ASSERT_EQ(Decode(frame, raw), DecodeStatus::kOk);
  EXPECT_EQ(raw.position_raw, kPositionRawNotAvailable);
  EXPECT_FALSE(ReadingsAvailable(raw));
  EXPECT_EQ(Encode(StateMsg{0, std::numeric_limits<double>::infinity(), 0}, 0, frame),
            EncodeStatus::kNotFinite);
  ASSERT_EQ(Decode(frame, raw), DecodeStatus::kOk);
  EXPECT_EQ(raw.velocity_raw, kVelocityRawNotAvailable);
  EXPECT_FALSE(ReadingsAvailable(raw));
  EXPECT_TRUE(std::isnan(Quantize(StateMsg{0, -std::numeric_limits<double>::infinity(), 0})
                             .velocity_rad_s));
  ASSERT_EQ(Encode(StateMsg{-1.0, -2.0, 0}, 0, frame), EncodeStatus::kOk);
  ASSERT_EQ(Decode(frame, raw), DecodeStatus::kOk);
  EXPECT_TRUE(ReadingsAvailable(raw));
}

TEST(StateMsgTest, NodeAbove15IsRefused) {
  CanFrame frame;
  EXPECT_EQ(Encode(StateMsg{}, 16, frame), EncodeStatus::kBadNode);
}

TEST(StateMsgTest, RejectsWrongCrcWrongDlcAndOtherIds) {
  CanFrame good;
  ASSERT_EQ(Encode(StateMsg{1.0, 2.0, 3}, 0, good), EncodeStatus::kOk);
  StateMsg out{7.0, 7.0, 7};

  CanFrame bad_crc = good;
  bad_crc.data[0] ^= 0x01;
  EXPECT_EQ(Decode(bad_crc, out), DecodeStatus::kBadCrc);

  CanFrame bad_payload = good;
  bad_payload.data[4] ^= 0x80;
  EXPECT_EQ(Decode(bad_payload, out), DecodeStatus::kBadCrc);

  CanFrame short_frame = good;
  short_frame.dlc = 7;
  EXPECT_EQ(Decode(short_frame, out), DecodeStatus::kBadLength);

  CanFrame other_id = good;
  other_id.id = MakeCanId(MessageId::kCommand, 0);
  EXPECT_EQ(Decode(other_id, out), DecodeStatus::kUnknownId);

  CanFrame extended = good;
  extended.id = 0x1010;
  EXPECT_EQ(Decode(extended, out), DecodeStatus::kUnknownId);

  // Nothing was written on any reject.
  EXPECT_EQ(out.position_rad, 7.0);
  EXPECT_EQ(out.counter, 7);
}

TEST(StateMsgTest, AnyNodeDecodes) {
  CanFrame frame;
  ASSERT_EQ(Encode(StateMsg{1.0, 2.0, 3}, 9, frame), EncodeStatus::kOk);
  StateMsg out;
  EXPECT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(NodeIdOf(frame.id), 9);
}

TEST(CommandMsgTest, RoundTripKeepsEchoFlagsAndQuantizesU) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2000.0, 2000.0);
  for (int i = 0; i < 10000; ++i) {
    const CommandMsg in{u(rng), static_cast<uint8_t>(i & 15), static_cast<uint8_t>((i * 7) & 15),
                        static_cast<uint8_t>(i & 0x0F)};
    CanFrame frame;
    ASSERT_EQ(Encode(in, 0, frame), EncodeStatus::kOk);
    EXPECT_EQ(frame.data[7], 0);
    CommandMsg out;
    ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
    EXPECT_LE(std::fabs(out.u_Nm - in.u_Nm), kTorqueLsb / 2 * (1 + 1e-9));
    EXPECT_EQ(out.counter, in.counter);
    EXPECT_EQ(out.echo_counter, in.echo_counter);
    EXPECT_EQ(out.flags, in.flags);
    const CommandMsg q = Quantize(in);
    EXPECT_EQ(Bits(q.u_Nm), Bits(out.u_Nm));
  }
}

TEST(CommandMsgTest, SaturatesAtInt32Limits) {
  CanFrame frame;
  EXPECT_EQ(Encode(CommandMsg{1e9, 0, 0, 0}, 0, frame), EncodeStatus::kSaturated);
  CommandMsg out;
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.u_Nm, 2147483647 / 1e6);
  EXPECT_EQ(Encode(CommandMsg{-1e9, 0, 0, 0}, 0, frame), EncodeStatus::kSaturated);
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.u_Nm, -2147483648.0 / 1e6);
}

TEST(CommandMsgTest, ReservedByteIsIgnoredOnReceive) {
  CanFrame frame;
  ASSERT_EQ(Encode(CommandMsg{1.5, 2, 1, kFwFlagOverrun}, 0, frame), EncodeStatus::kOk);
  frame.data[7] = 0x5A;
  frame.data[0] = E2eCrc(kCommandDataId, frame);  // a sender that sets it, CRC still right
  CommandMsg out;
  EXPECT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.u_Nm, 1.5);
  EXPECT_EQ(out.flags, kFwFlagOverrun);
}

TEST(FaultInjectMsgTest, OverrideRoundTripsWithSixBytes) {
  CanFrame frame;
  ASSERT_EQ(Encode(FaultInjectMsg{FaultMode::kOverrideDelta, 0.25, 6}, 0, frame),
            EncodeStatus::kOk);
  EXPECT_EQ(frame.id, 0x030U);
  EXPECT_EQ(frame.dlc, 6);
  EXPECT_EQ(frame.data[1], 0x16);  // mode 1 in high nibble, counter 6
  EXPECT_EQ(frame.data[2] | (frame.data[3] << 8), 2500);
  FaultInjectMsg out;
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.mode, FaultMode::kOverrideDelta);
  EXPECT_EQ(out.delta, 0.25);
  EXPECT_EQ(out.counter, 6);
  // bytes past the DLC are don't-care
  frame.data[6] = 0xFF;
  EXPECT_EQ(Decode(frame, out), DecodeStatus::kOk);
}

TEST(FaultInjectMsgTest, LinkLossOverrideRoundTripsAndOtherModesSendZero) {
  CanFrame frame;
  ASSERT_EQ(Encode(FaultInjectMsg{FaultMode::kOverrideLinkLoss, 0.3, 2, 0.125}, 0, frame),
            EncodeStatus::kOk);
  EXPECT_EQ(frame.data[1], 0x22);  // mode 2, counter 2
  EXPECT_EQ(frame.data[4] | (frame.data[5] << 8), 1250);
  FaultInjectMsg out;
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.mode, FaultMode::kOverrideLinkLoss);
  EXPECT_EQ(out.loss_share, 0.125);
  EXPECT_EQ(out.delta, 1.0) << "mode 2 sends delta 1.0";
  ASSERT_EQ(Encode(FaultInjectMsg{FaultMode::kOverrideDelta, 0.5, 3, 0.4}, 0, frame),
            EncodeStatus::kOk);
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.loss_share, 0.0) << "mode 1 sends loss 0";
  EXPECT_EQ(Encode(FaultInjectMsg{FaultMode::kOverrideLinkLoss, 1.0, 4, 1.5}, 0, frame),
            EncodeStatus::kSaturated);
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.loss_share, 1.0);
}

TEST(FaultInjectMsgTest, ClearModeDecodesWithDeltaOne) {
  CanFrame frame;
  ASSERT_EQ(Encode(FaultInjectMsg{FaultMode::kFollowSchedule, 0.3, 0}, 0, frame),
            EncodeStatus::kOk);
  FaultInjectMsg out;
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.mode, FaultMode::kFollowSchedule);
  EXPECT_EQ(out.delta, 1.0);
  EXPECT_EQ(Quantize(FaultInjectMsg{FaultMode::kFollowSchedule, 0.3, 0}).delta, 1.0);
}

TEST(FaultInjectMsgTest, EncoderClampsDeltaIntoZeroOne) {
  CanFrame frame;
  FaultInjectMsg out;
  EXPECT_EQ(Encode(FaultInjectMsg{FaultMode::kOverrideDelta, 0.0, 0}, 0, frame),
            EncodeStatus::kSaturated);
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.delta, 1e-4);
  EXPECT_EQ(Encode(FaultInjectMsg{FaultMode::kOverrideDelta, 1.7, 0}, 0, frame),
            EncodeStatus::kSaturated);
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.delta, 1.0);
}

CanFrame RawFaultFrame(uint8_t mode, uint16_t raw_delta, uint16_t raw_loss = 0) {
  CanFrame frame;
  frame.id = 0x030;
  frame.dlc = 6;
  frame.data[1] = static_cast<uint8_t>(mode << 4);
  frame.data[2] = static_cast<uint8_t>(raw_delta & 0xFF);
  frame.data[3] = static_cast<uint8_t>(raw_delta >> 8);
  frame.data[4] = static_cast<uint8_t>(raw_loss & 0xFF);
  frame.data[5] = static_cast<uint8_t>(raw_loss >> 8);
  E2eProtect(kFaultInjectDataId, 0, frame);
  return frame;
}

TEST(FaultInjectMsgTest, ClearModeSendsDeltaOne) {
  CanFrame frame;
  ASSERT_EQ(Encode(FaultInjectMsg{FaultMode::kFollowSchedule, 0.3, 0}, 0, frame),
            EncodeStatus::kOk);
  EXPECT_EQ(frame.data[2] | (frame.data[3] << 8), 10000);
}

TEST(FaultInjectMsgTest, DeltaOutsideZeroOneIsOutOfRange) {
  FaultInjectMsg out;
  EXPECT_EQ(Decode(RawFaultFrame(1, 0), out), DecodeStatus::kOutOfRange);
  EXPECT_EQ(Decode(RawFaultFrame(1, 10001), out), DecodeStatus::kOutOfRange);
  EXPECT_EQ(Decode(RawFaultFrame(1, 65535), out), DecodeStatus::kOutOfRange);
  EXPECT_EQ(Decode(RawFaultFrame(1, 10000), out), DecodeStatus::kOk);
  EXPECT_EQ(Decode(RawFaultFrame(1, 1), out), DecodeStatus::kOk);
  EXPECT_EQ(Decode(RawFaultFrame(3, 5000), out), DecodeStatus::kOutOfRange);  // unknown mode
  EXPECT_EQ(Decode(RawFaultFrame(2, 5000, 10000), out), DecodeStatus::kOk);
  EXPECT_EQ(Decode(RawFaultFrame(2, 5000, 10001), out), DecodeStatus::kOutOfRange);  // loss > 1
  EXPECT_EQ(Decode(RawFaultFrame(0, 0), out), DecodeStatus::kOutOfRange);     // also in mode 0
  EXPECT_EQ(Decode(RawFaultFrame(0, 3000), out), DecodeStatus::kOk);
  EXPECT_EQ(out.delta, 1.0) << "mode 0 decodes as no fault";
}

TEST(FaultInjectMsgTest, EightByteFaultFrameIsBadLength) {
  CanFrame frame = RawFaultFrame(1, 5000);
  frame.dlc = 8;
  FaultInjectMsg out;
  EXPECT_EQ(Decode(frame, out), DecodeStatus::kBadLength);
}

TEST(RunControlMsgTest, RoundTripsAndRejectsBadCommands) {
  CanFrame frame;
  ASSERT_EQ(Encode(RunControlMsg{RunCommand::kStartLockstep, 100000, 1}, 0, frame),
            EncodeStatus::kOk);
  RunControlMsg out;
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.command, RunCommand::kStartLockstep);
  EXPECT_EQ(out.period_ns, 100000U);
  EXPECT_EQ(out.counter, 1);

  ASSERT_EQ(Encode(RunControlMsg{RunCommand::kStop, 100000, 2}, 0, frame), EncodeStatus::kOk);
  EXPECT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.command, RunCommand::kStop);
  ASSERT_EQ(Encode(RunControlMsg{RunCommand::kStop, 0, 2}, 0, frame), EncodeStatus::kOk);
  EXPECT_EQ(Decode(frame, out), DecodeStatus::kOutOfRange);

  ASSERT_EQ(Encode(RunControlMsg{RunCommand::kStartRealTime, 0, 3}, 0, frame), EncodeStatus::kOk);
  EXPECT_EQ(Decode(frame, out), DecodeStatus::kOutOfRange);  // a period is required

  ASSERT_EQ(Encode(RunControlMsg{static_cast<RunCommand>(0), 1000, 3}, 0, frame),
            EncodeStatus::kOk);
  EXPECT_EQ(Decode(frame, out), DecodeStatus::kOutOfRange);
  ASSERT_EQ(Encode(RunControlMsg{static_cast<RunCommand>(9), 1000, 3}, 0, frame),
            EncodeStatus::kOk);
  EXPECT_EQ(Decode(frame, out), DecodeStatus::kOutOfRange);
}

TEST(PlantStatusMsgTest, RoundTripsAndCarriesTheProtocolVersion) {
  CanFrame frame;
  const PlantStatusMsg in{PlantMode::kRealTime, 123456789U,
                          kPlantFlagActuatorSaturated | kPlantFlagE2eErrors, 99, 12};
  ASSERT_EQ(Encode(in, 0, frame), EncodeStatus::kOk);
  EXPECT_EQ(frame.data[7], kProtocolVersion);
  PlantStatusMsg out;
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.mode, PlantMode::kRealTime);
  EXPECT_EQ(out.step, 123456789U);
  EXPECT_EQ(out.flags, in.flags);
  EXPECT_EQ(out.protocol_version, kProtocolVersion);  // the encoder always sends its own
  EXPECT_EQ(out.counter, 12);

  ASSERT_EQ(Encode(PlantStatusMsg{static_cast<PlantMode>(4), 0, 0, 1, 0}, 0, frame),
            EncodeStatus::kOk);
  EXPECT_EQ(Decode(frame, out), DecodeStatus::kOutOfRange);
}

TEST(FirmwareStatusMsgTest, RoundTripsAndRejectsUnknownTaskState) {
  CanFrame frame;
  const FirmwareStatusMsg in{TaskState::kSafe, 65535, 42, kFwFlagSafeState, 1, 15};
  ASSERT_EQ(Encode(in, 2, frame), EncodeStatus::kOk);
  EXPECT_EQ(frame.id, 0x112U);
  FirmwareStatusMsg out;
  ASSERT_EQ(Decode(frame, out), DecodeStatus::kOk);
  EXPECT_EQ(out.task_state, TaskState::kSafe);
  EXPECT_EQ(out.rejected_frames, 65535);
  EXPECT_EQ(out.overruns, 42);
  EXPECT_EQ(out.flags, kFwFlagSafeState);
  EXPECT_EQ(out.protocol_version, kProtocolVersion);
  EXPECT_EQ(out.counter, 15);

  ASSERT_EQ(Encode(FirmwareStatusMsg{static_cast<TaskState>(3), 0, 0, 0, 1, 0}, 0, frame),
            EncodeStatus::kOk);
  EXPECT_EQ(Decode(frame, out), DecodeStatus::kOutOfRange);
}

TEST(ReceiveTest, AppliesOnlyNewDataAndCountsTheRest) {
  E2eChecker checker;
  StateMsg applied{};
  CanFrame frame;
  ASSERT_EQ(Encode(StateMsg{1.0, 0.0, 15}, 0, frame), EncodeStatus::kOk);
  EXPECT_EQ(Receive(frame, checker, applied), E2eResult::kOk);
  EXPECT_EQ(applied.position_rad, 1.0);

  CanFrame same = frame;
  EXPECT_EQ(Receive(same, checker, applied), E2eResult::kRepeated);  // the same frame again
  EXPECT_EQ(applied.position_rad, 1.0);

  ASSERT_EQ(Encode(StateMsg{2.0, 0.0, 15}, 0, frame), EncodeStatus::kOk);
  EXPECT_EQ(Receive(frame, checker, applied), E2eResult::kWrongSequence)
      << "another frame under a used counter is a conflict, not a repeat";
  EXPECT_EQ(applied.position_rad, 1.0);

  ASSERT_EQ(Encode(StateMsg{3.0, 0.0, 0}, 0, frame), EncodeStatus::kOk);  // wrap 15 -> 0
  frame.data[0] ^= 0x40;
  EXPECT_EQ(Receive(frame, checker, applied), E2eResult::kBadCrc);
  EXPECT_EQ(applied.position_rad, 1.0);
  frame.data[0] ^= 0x40;
  EXPECT_EQ(Receive(frame, checker, applied), E2eResult::kOk);
  EXPECT_EQ(applied.position_rad, 3.0);
  EXPECT_EQ(checker.counters().Rejected(), 2U);
}

// The control task decodes State as raw integers and scales them in its own
// scalar; in double that is exactly the codec's StateMsg value.
TEST(StateRawMsg, DecodesTheSameFrameAsStateMsgWithRawIntegers) {
  for (const double x : {0.0, 1e-6, -1e-6, 0.785398, -3.141593, 134.217727, -134.217727}) {
    for (const double v : {0.0, 1e-4, -2.5, 838.8607, -838.8607}) {
      CanFrame f{};
      ASSERT_EQ(Encode(StateMsg{x, v, 7}, 3, f), EncodeStatus::kOk);
      StateMsg s{};
      StateRawMsg r{};
      ASSERT_EQ(Decode(f, s), DecodeStatus::kOk);
      ASSERT_EQ(Decode(f, r), DecodeStatus::kOk);
      EXPECT_EQ(r.counter, 7);
      EXPECT_EQ(r.position_raw, std::llround(x * kPositionScale));
      EXPECT_EQ(r.velocity_raw, std::llround(v * kVelocityScale));
      EXPECT_EQ(static_cast<double>(r.position_raw) / kPositionScale, s.position_rad);
      EXPECT_EQ(static_cast<double>(r.velocity_raw) / kVelocityScale, s.velocity_rad_s);
    }
  }
}

TEST(StateRawMsg, RejectsWhatStateMsgRejects) {
  CanFrame f{};
  ASSERT_EQ(Encode(StateMsg{0.5, 1.0, 1}, 0, f), EncodeStatus::kOk);
  f.data[3] ^= 0x10;  // CRC no longer matches
  StateMsg s{};
  StateRawMsg r{};
  EXPECT_EQ(Decode(f, s), DecodeStatus::kBadCrc);
  EXPECT_EQ(Decode(f, r), DecodeStatus::kBadCrc);
  f.dlc = 7;
  EXPECT_EQ(Decode(f, r), DecodeStatus::kBadLength);
}

TEST(CommandRawMsg, EncodesTheFrameCommandMsgEncodesForTheSameInteger) {
  for (const double u : {0.0, 1e-6, -1e-6, 7.033348, -12.0, 2147.483647, -2147.483648}) {
    const CommandMsg c{u, 5, 4, kFwFlagStateStale, 0xA7};
    CommandRawMsg r{};
    r.u_raw = static_cast<int32_t>(std::llround(u * kTorqueScale));
    r.counter = 5;
    r.echo_counter = 4;
    r.flags = kFwFlagStateStale;
    r.state_digest = 0xA7;
    CanFrame a{};
    CanFrame b{};
    ASSERT_EQ(Encode(c, 2, a), EncodeStatus::kOk);
    ASSERT_EQ(Encode(r, 2, b), EncodeStatus::kOk);
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.dlc, b.dlc);
    EXPECT_EQ(a.data, b.data) << "u = " << u;
    CommandMsg back{};
    ASSERT_EQ(Decode(b, back), DecodeStatus::kOk);
    EXPECT_EQ(back.u_Nm, static_cast<double>(r.u_raw) / kTorqueScale);
  }
}

}  // namespace
}  // namespace hil::protocol
