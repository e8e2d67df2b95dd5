// SLCAN line codec (common/bus/slcan.hpp) and bus::SlcanBus over a fake UART:
// frames both ways, the open handshake of each role, and every kind of bad
// line counted and dropped without reaching the task.
#include "common/bus/slcan_bus.hpp"

#include <gtest/gtest.h>

#include <string>

#include "common/protocol/messages.hpp"
#include "tests/bus/fake_serial_port.hpp"
#include "common/host/alloc_counter.hpp"

namespace hil::bus {
namespace {

using testing::FakeSerialPort;

protocol::CanFrame Frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  protocol::CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (const auto b : bytes) f.data[i++] = b;
  return f;
}

slcan::ParsedLine Parse(const std::string& line) {
  return slcan::ParseLine(line.data(), line.size());
}

TEST(SlcanCodecTest, EncodesUpperCaseIdDlcAndData) {
  char out[slcan::kMaxFrameLineLength];
  const auto n = slcan::EncodeFrame(Frame(0x1A5, {0x00, 0xFF, 0x3c}), out);
  EXPECT_EQ(std::string(out, n), "t1A5300FF3C\r");
  const auto empty = slcan::EncodeFrame(Frame(0x7FF, {}), out);
  EXPECT_EQ(std::string(out, empty), "t7FF0\r");
  const auto full = slcan::EncodeFrame(Frame(0, {1, 2, 3, 4, 5, 6, 7, 8}), out);
  EXPECT_EQ(full, slcan::kMaxFrameLineLength);
}

TEST(SlcanCodecTest, RefusesToEncodeInvalidFrames) {
  char out[slcan::kMaxFrameLineLength];
  auto f = Frame(0x800, {});
  EXPECT_EQ(slcan::EncodeFrame(f, out), 0U);
  f = Frame(0x100, {});
  f.dlc = 9;
  EXPECT_EQ(slcan::EncodeFrame(f, out), 0U);
}

TEST(SlcanCodecTest, ParsesWhatItEncodesForEveryDlc) {
  for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) {
    protocol::CanFrame f;
    f.id = 0x123U + dlc;
    f.dlc = dlc;
    for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0 + 7 * i);
    char out[slcan::kMaxFrameLineLength];
    const auto n = slcan::EncodeFrame(f, out);
    const auto parsed = slcan::ParseLine(out, n - 1);  // without '\r'
    ASSERT_EQ(parsed.kind, slcan::LineKind::kDataFrame) << std::string(out, n);
    EXPECT_EQ(parsed.frame.id, f.id);
    EXPECT_EQ(parsed.frame.dlc, f.dlc);
    EXPECT_EQ(parsed.frame.data, f.data);
  }
}

TEST(SlcanCodecTest, AcceptsLowerCaseHexAndATimestampSuffix) {
  const auto lower = Parse("t1ab2beef");
  ASSERT_EQ(lower.kind, slcan::LineKind::kDataFrame);
  EXPECT_EQ(lower.frame.id, 0x1ABU);
  EXPECT_EQ(lower.frame.data[0], 0xBE);
  // dlc 1 with 4 digits after the id: neither 2 (bare) nor 2 + 4 (stamped).
  EXPECT_EQ(Parse("t10010012").kind, slcan::LineKind::kMalformed);
  const auto with_stamp = Parse("t10010012AB");          // dlc 1, data 00, time stamp 12AB
  ASSERT_EQ(with_stamp.kind, slcan::LineKind::kDataFrame);
  EXPECT_EQ(with_stamp.frame.dlc, 1);
  EXPECT_EQ(with_stamp.frame.data[0], 0x00);
}

TEST(SlcanCodecTest, MalformedLinesAreNeverFrames) {
  for (const char* bad : {
           "t12",            // no dlc
           "t1234",          // dlc 4, no data
           "t12330011",      // dlc 3, two bytes
           "t1233001122334",  // dlc 3, one digit too many (and no 4-digit time stamp)
           "t800100",        // id > 0x7FF
           "t12390011223344556677",  // dlc 9
           "t12G100",        // bad hex in id
           "t1231Z0",        // bad hex in data
           "t12310 ",        // space
           "x",              // unknown command
           "O1",             // command with trailing garbage
           "S9",             // bitrate code out of range
           "s12G4",          // bad BTR hex
           "Z2",             // time stamps: only 0/1
       }) {
    EXPECT_EQ(Parse(bad).kind, slcan::LineKind::kMalformed) << bad;
  }
  EXPECT_EQ(slcan::ParseLine("t1230", 31).kind, slcan::LineKind::kMalformed);  // overlong
}

TEST(SlcanCodecTest, ClassifiesCommandsAndOtherFrames) {
  EXPECT_EQ(Parse("").kind, slcan::LineKind::kAck);
  EXPECT_EQ(Parse("O").kind, slcan::LineKind::kOpen);
  EXPECT_EQ(Parse("C").kind, slcan::LineKind::kClose);
  EXPECT_EQ(Parse("L").kind, slcan::LineKind::kListenOnly);
  const auto s = Parse("S6");
  EXPECT_EQ(s.kind, slcan::LineKind::kBitrate);
  EXPECT_EQ(slcan::BitrateOfCode(s.argument), 500'000U);
  const auto btr = Parse("s031C");
  EXPECT_EQ(btr.kind, slcan::LineKind::kBitTiming);
  EXPECT_EQ(btr.argument, 0x031CU);
  EXPECT_EQ(Parse("T1234567820011").kind, slcan::LineKind::kExtendedFrame);
  EXPECT_EQ(Parse("T2000000010").kind, slcan::LineKind::kMalformed);  // 29-bit range
  EXPECT_EQ(Parse("r1232").kind, slcan::LineKind::kRemoteFrame);
  EXPECT_EQ(Parse("z").kind, slcan::LineKind::kTransmitAck);
  EXPECT_EQ(Parse("V1013").kind, slcan::LineKind::kReply);
  EXPECT_EQ(Parse("V").kind, slcan::LineKind::kVersion);
  EXPECT_EQ(Parse("F").kind, slcan::LineKind::kStatusFlags);
}

// --- kApplication: the firmware in front of slcanpty -------------------------

class SlcanApplicationTest : public ::testing::Test {
 protected:
  FakeSerialPort port;
  SlcanBus<4> bus{port, SlcanConfig{SlcanRole::kApplication, 8, 50}};

  void OpenChannel() {
    bus.Service(0);
    ASSERT_EQ(port.Take(), "S8\r");
    port.Inject("\r");
    bus.Service(1);
    ASSERT_EQ(port.Take(), "O\r");
    port.Inject("\r");
    bus.Service(2);
    ASSERT_TRUE(bus.IsOpen());
  }
};

TEST_F(SlcanApplicationTest, OpensWithBitrateThenOpenEachAfterItsAck) {
  OpenChannel();
  bus.Service(1000);
  EXPECT_EQ(port.Take(), "");  // open: nothing repeated
  EXPECT_EQ(bus.slcan_stats().open_attempts, 2U);
}

TEST_F(SlcanApplicationTest, RepeatsTheOpenSequenceUntilTheLineAnswers) {
  bus.Service(0);
  EXPECT_EQ(port.Take(), "S8\r");
  bus.Service(49);
  EXPECT_EQ(port.Take(), "");  // within open_retry_ns
  bus.Service(50);
  EXPECT_EQ(port.Take(), "S8\r");  // lost (QEMU dropped it): again
  port.Inject("\r");
  bus.Service(60);
  EXPECT_EQ(port.Take(), "O\r");
  bus.Service(110);
  EXPECT_EQ(port.Take(), "O\r");  // the O is repeated too
  EXPECT_FALSE(bus.IsOpen());
  port.Inject("\r");
  bus.Service(111);
  EXPECT_TRUE(bus.IsOpen());
}

TEST_F(SlcanApplicationTest, ANackRestartsTheSequenceAtTheBitrate) {
  bus.Service(0);
  port.Take();
  port.Inject("\r");
  bus.Service(1);
  EXPECT_EQ(port.Take(), "O\r");
  port.Inject("\a");
  bus.Service(2);
  EXPECT_FALSE(bus.IsOpen());
  bus.Service(60);
  EXPECT_EQ(port.Take(), "S8\r");
  EXPECT_EQ(bus.slcan_stats().nacks_rx, 1U);
}

TEST_F(SlcanApplicationTest, FramesCrossBothWays) {
  OpenChannel();
  ASSERT_TRUE(bus.Send(Frame(0x201, {0xAA, 0xBB, 0xCC})));
  EXPECT_EQ(port.Take(), "t2013AABBCC\r");
  port.Inject("t2002DEAD\rz\r");
  protocol::CanFrame got;
  ASSERT_TRUE(bus.Receive(got));
  EXPECT_EQ(got.id, 0x200U);
  EXPECT_EQ(got.dlc, 2);
  EXPECT_EQ(got.data[0], 0xDE);
  EXPECT_EQ(got.data[1], 0xAD);
  EXPECT_FALSE(bus.Receive(got));
  EXPECT_EQ(bus.Stats().rx, 1U);
  EXPECT_EQ(bus.Stats().tx, 1U);
  EXPECT_EQ(bus.slcan_stats().transmit_acks_rx, 1U);
}

TEST_F(SlcanApplicationTest, AFrameSplitAcrossReadsIsAssembled) {
  OpenChannel();
  protocol::CanFrame got;
  port.Inject("t10");
  EXPECT_FALSE(bus.Receive(got));
  port.Inject("01");
  EXPECT_FALSE(bus.Receive(got));
  port.Inject("7F\r\n");
  ASSERT_TRUE(bus.Receive(got));
  EXPECT_EQ(got.id, 0x100U);
  EXPECT_EQ(got.data[0], 0x7F);
  EXPECT_EQ(bus.slcan_stats().malformed_lines, 0U);  // the "\n" of "\r\n" is no line
}

TEST_F(SlcanApplicationTest, MalformedLinesAreCountedAndNeverDelivered) {
  OpenChannel();
  // Each bad line is followed by a good one: the parser resynchronises on '\r'.
  port.Inject("t1002AA\r");                                 // dlc 2, one byte
  port.Inject("t9991AA\r");                                 // id > 0x7FF
  port.Inject("tXYZ1AA\r");                                 // not hex
  port.Inject(std::string(40, 'A') + "\r");                 // overlong
  port.Inject("t1001" "\a" "AA\r");                         // a bell inside a line
  port.Inject("O\r");                                       // a command from the adapter
  port.Inject("t1011AA\r");                                 // the one good frame
  protocol::CanFrame got;
  ASSERT_TRUE(bus.Receive(got));
  EXPECT_EQ(got.id, 0x101U);
  EXPECT_FALSE(bus.Receive(got));
  const auto& s = bus.slcan_stats();
  EXPECT_EQ(s.malformed_lines, 6U);
  EXPECT_EQ(s.overlong_lines, 1U);
  EXPECT_EQ(s.frames_rx, 1U);
  EXPECT_EQ(bus.Stats().rx, 1U);
  EXPECT_EQ(bus.Stats().rx_error_frames, 6U);
  EXPECT_EQ(port.Take(), "");  // an application never answers the adapter
}

TEST_F(SlcanApplicationTest, ExtendedAndRemoteFramesAreIgnoredAndCounted) {
  OpenChannel();
  port.Inject("T000001001AB\rr1000\rR000001000\r");
  protocol::CanFrame got;
  EXPECT_FALSE(bus.Receive(got));
  EXPECT_EQ(bus.Stats().rx_ignored, 3U);
  EXPECT_EQ(bus.slcan_stats().malformed_lines, 0U);
}

TEST_F(SlcanApplicationTest, AFullReceiveRingCountsAnOverrunAndKeepsTheOldest) {
  OpenChannel();
  for (int i = 0; i < 6; ++i) port.Inject("t10" + std::to_string(i) + "0\r");
  protocol::CanFrame got;
  ASSERT_TRUE(bus.Receive(got));
  EXPECT_EQ(got.id, 0x100U);
  EXPECT_EQ(bus.Stats().rx_overruns, 2U);  // ring of 4
}

TEST_F(SlcanApplicationTest, ASlowTransmitterQueuesWholeFramesAndRefusesWhenFull) {
  OpenChannel();
  port.write_budget = 0;  // the line is stuck
  int queued = 0;
  while (bus.Send(Frame(0x123, {1, 2, 3, 4, 5, 6, 7, 8}))) ++queued;
  EXPECT_EQ(queued, static_cast<int>(256 / slcan::kMaxFrameLineLength));
  EXPECT_EQ(bus.Stats().tx_dropped_enobufs, 1U);
  port.write_budget = static_cast<std::size_t>(-1);
  port.write_limit = 5;  // drains a few bytes per call
  for (int i = 0; i < 100; ++i) bus.Service(1000);
  const std::string sent = port.Take();
  EXPECT_EQ(sent.size(), static_cast<std::size_t>(queued) * slcan::kMaxFrameLineLength);
  EXPECT_EQ(sent.substr(0, 22), "t12380102030405060708\r");
}

TEST_F(SlcanApplicationTest, SendRefusesInvalidFrames) {
  OpenChannel();
  auto f = Frame(0x800, {});
  EXPECT_FALSE(bus.Send(f));
  EXPECT_EQ(bus.Stats().tx_errors, 1U);
  EXPECT_EQ(port.Take(), "");
}

TEST_F(SlcanApplicationTest, WaitReadableParsesPastAcksToTheNextFrame) {
  OpenChannel();
  port.Inject("z\rt1230\r");
  EXPECT_TRUE(bus.WaitReadable(1000));
  port.Inject("z\r");
  protocol::CanFrame got;
  ASSERT_TRUE(bus.Receive(got));
  EXPECT_FALSE(bus.WaitReadable(1000));
}

TEST(SlcanAllocationTest, ReceiveAndSendDoNotAllocate) {
  FakeSerialPort port;
  SlcanBus<128> bus{port, SlcanConfig{SlcanRole::kApplication, 8, 50}};
  bus.Service(0);
  port.Inject("\r\r");
  bus.Service(1);
  ASSERT_TRUE(bus.IsOpen());
  for (int i = 0; i < 100; ++i) port.Inject("t2002DEAD\r");
  port.ReserveTx(100 * slcan::kMaxFrameLineLength);  // the fake's buffer, not the bus's
  protocol::CanFrame got;
  int echoed = 0;
  const auto before = host::AllocationCount();
  for (int i = 0; i < 100; ++i) {
    if (bus.Receive(got) && bus.Send(got)) ++echoed;
  }
  EXPECT_EQ(host::AllocationCount(), before);
  EXPECT_EQ(echoed, 100);
}

// --- kAdapter: the firmware in front of slcand --------------------------------

class SlcanAdapterTest : public ::testing::Test {
 protected:
  FakeSerialPort port;
  SlcanBus<4> bus{port, SlcanConfig{SlcanRole::kAdapter, 8, 0}};

  std::string Answer(const std::string& line) {
    port.Inject(line);
    bus.Service(0);
    return port.Take();
  }
};

TEST_F(SlcanAdapterTest, AnswersTheCommandsSlcandSendsAndOpens) {
  EXPECT_EQ(Answer("C\r"), "\r");
  EXPECT_EQ(Answer("S6\r"), "\r");
  EXPECT_EQ(bus.bitrate_code(), 6);
  EXPECT_FALSE(bus.IsOpen());
  EXPECT_EQ(Answer("O\r"), "\r");
  EXPECT_TRUE(bus.IsOpen());
  EXPECT_EQ(Answer("O\r"), "\a");   // already open
  EXPECT_EQ(Answer("S4\r"), "\a");  // no bitrate change while open
  EXPECT_EQ(Answer("C\r"), "\r");
  EXPECT_FALSE(bus.IsOpen());
  EXPECT_EQ(Answer("V\r"), "V0100\r");
  EXPECT_EQ(Answer("N\r"), "NHIL0\r");
  EXPECT_EQ(Answer("Z1\r"), "\a");  // no time stamps
  EXPECT_EQ(Answer("Z0\r"), "\r");
  EXPECT_EQ(Answer("s031C\r"), "\r");
}

TEST_F(SlcanAdapterTest, FramesFlowOnlyWhileOpen) {
  EXPECT_EQ(Answer("t1001AA\r"), "\a");
  EXPECT_FALSE(bus.Send(Frame(0x200, {1})));
  EXPECT_EQ(bus.slcan_stats().frames_closed, 1U);
  EXPECT_EQ(Answer("O\r"), "\r");
  EXPECT_EQ(Answer("t1001AA\r"), "z\r");
  protocol::CanFrame got;
  ASSERT_TRUE(bus.Receive(got));
  EXPECT_EQ(got.data[0], 0xAA);
  ASSERT_TRUE(bus.Send(Frame(0x200, {1})));
  EXPECT_EQ(port.Take(), "t200101\r");
}

TEST_F(SlcanAdapterTest, MalformedLinesAreNackedCountedAndNotApplied) {
  EXPECT_EQ(Answer("O\r"), "\r");
  EXPECT_EQ(Answer("t1002AA\r"), "\a");
  EXPECT_EQ(Answer("Q?\r"), "\a");
  EXPECT_EQ(Answer("t1001AA\r"), "z\r");
  protocol::CanFrame got;
  ASSERT_TRUE(bus.Receive(got));
  EXPECT_FALSE(bus.Receive(got));
  EXPECT_EQ(bus.slcan_stats().malformed_lines, 2U);
}

TEST_F(SlcanAdapterTest, StatusFlagsReportAnOverrunOnce) {
  EXPECT_EQ(Answer("O\r"), "\r");
  for (int i = 0; i < 5; ++i) port.Inject("t1000\r");
  bus.Service(0);
  port.Take();
  EXPECT_EQ(Answer("F\r"), "F08\r");
  EXPECT_EQ(Answer("F\r"), "F00\r");
}

}  // namespace
}  // namespace hil::bus
