// SocketCanBus on a real vcan0 (label vcan: run through tools/vcan where the
// host kernel has no CAN). Without vcan0 the tests skip, unless
// HIL_REQUIRE_VCAN=1 is set, then they fail.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>

#include "common/protocol/messages.hpp"
#include "common/host/socketcan_bus.hpp"

namespace hil::host {
namespace {

using bus::IdFilter;
using protocol::CanFrame;
using Clock = std::chrono::steady_clock;

const char* Interface() {
  const char* name = std::getenv("HIL_VCAN_IFACE");
  return name != nullptr && name[0] != '\0' ? name : "vcan0";
}

bool RequireVcan() {
  const char* v = std::getenv("HIL_REQUIRE_VCAN");
  return v != nullptr && std::string(v) == "1";
}

// Opens bus on the test interface, or skips/fails the test if there is none.
#define OPEN_OR_SKIP(bus, options)                              \
  do {                                                          \
    const Status open_error = (bus).Open(options);              \
    if (!open_error.ok()) {                                     \
      if (RequireVcan()) FAIL() << open_error.Message();        \
      if ((bus).open_error() == SocketCanErrc::kNoCanSupport || \
          (bus).open_error() == SocketCanErrc::kNoSuchInterface || \
          (bus).open_error() == SocketCanErrc::kInterfaceDown) { \
        GTEST_SKIP() << open_error.Message();                   \
      }                                                         \
      FAIL() << open_error.Message();                           \
    }                                                           \
  } while (0)

SocketCanOptions OptionsWith(const IdFilter* filters, std::size_t count) {
  SocketCanOptions options;
  options.interface = Interface();
  options.filters = filters;
  options.filter_count = count;
  return options;
}

CanFrame Frame(uint32_t id, uint8_t dlc, uint8_t seed) {
  CanFrame frame;
  frame.id = id;
  frame.dlc = dlc;
  for (uint8_t i = 0; i < 8; ++i) frame.data[i] = static_cast<uint8_t>(seed + 17 * i);
  return frame;
}

// Waits up to timeout for the next frame.
bool ReceiveWithin(SocketCanBus& bus, CanFrame& frame, int64_t timeout_ns = 1000000000) {
  const auto deadline = Clock::now() + std::chrono::nanoseconds(timeout_ns);
  while (true) {
    if (bus.Receive(frame)) return true;
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - Clock::now());
    if (left.count() <= 0) return false;
    (void)bus.WaitReadable(left.count());
  }
}

// A plain raw socket, for frames our bus never sends (error, extended).
class RawSocket {
 public:
  bool Open() {
    fd_ = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd_ < 0) return false;
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, Interface(), IFNAMSIZ - 1);
    if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) return false;
    sockaddr_can address{};
    address.can_family = AF_CAN;
    address.can_ifindex = ifr.ifr_ifindex;
    return ::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
  }
  ~RawSocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool Write(const can_frame& frame) {
    return ::write(fd_, &frame, sizeof frame) == static_cast<ssize_t>(sizeof frame);
  }

 private:
  int fd_ = -1;
};

TEST(SocketCanVcanTest, FrameSentOnOneSocketArrivesOnAnotherUnchanged) {
  const IdFilter only_this[] = {{0x5A1, 0x7FF}};
  SocketCanBus sender;
  SocketCanBus receiver;
  OPEN_OR_SKIP(sender, OptionsWith(only_this, 1));
  OPEN_OR_SKIP(receiver, OptionsWith(only_this, 1));

  for (uint8_t dlc = 0; dlc <= 8; ++dlc) {
    const CanFrame sent = Frame(0x5A1, dlc, dlc);
    ASSERT_TRUE(sender.Send(sent));
    CanFrame got;
    ASSERT_TRUE(ReceiveWithin(receiver, got)) << "dlc " << int{dlc};
    EXPECT_EQ(got.id, sent.id);
    ASSERT_EQ(got.dlc, dlc);
    for (uint8_t i = 0; i < dlc; ++i) EXPECT_EQ(got.data[i], sent.data[i]);
    for (uint8_t i = dlc; i < 8; ++i) EXPECT_EQ(got.data[i], 0) << "bytes past the DLC zeroed";
  }
  EXPECT_EQ(sender.Stats().tx, 9U);
  EXPECT_EQ(receiver.Stats().rx, 9U);
  CanFrame own;
  EXPECT_FALSE(sender.Receive(own)) << "a socket does not receive its own frames";
}

TEST(SocketCanVcanTest, EncodedProtocolFrameDecodesAfterTheBus) {
  const IdFilter state[] = {bus::MessageFilter(protocol::MessageId::kState)};
  SocketCanBus plant;
  SocketCanBus firmware;
  OPEN_OR_SKIP(plant, OptionsWith(state, 1));
  OPEN_OR_SKIP(firmware, OptionsWith(state, 1));
  CanFrame frame;
  ASSERT_EQ(protocol::Encode(protocol::StateMsg{0.123456, -7.5, 9}, 5, frame),
            protocol::EncodeStatus::kOk);
  ASSERT_TRUE(plant.Send(frame));
  CanFrame got;
  ASSERT_TRUE(ReceiveWithin(firmware, got));
  protocol::StateMsg msg;
  ASSERT_EQ(protocol::Decode(got, msg), protocol::DecodeStatus::kOk);
  EXPECT_EQ(msg.position_rad, 0.123456);
  EXPECT_EQ(msg.velocity_rad_s, -7.5);
  EXPECT_EQ(msg.counter, 9);
}

TEST(SocketCanVcanTest, KernelFiltersDropOtherIdsExtendedAndRemoteFrames) {
  const IdFilter wanted[] = {{0x5B3, 0x7FF}, {0x5C0, 0x7F0}};
  const IdFilter all_test_ids[] = {{0x500, 0x700}};
  SocketCanBus sender;
  SocketCanBus receiver;
  OPEN_OR_SKIP(sender, OptionsWith(all_test_ids, 1));
  OPEN_OR_SKIP(receiver, OptionsWith(wanted, 2));
  RawSocket raw;
  ASSERT_TRUE(raw.Open());

  ASSERT_TRUE(sender.Send(Frame(0x5B2, 8, 1)));  // not wanted
  can_frame extended{};
  extended.can_id = 0x5B3 | CAN_EFF_FLAG;  // same low bits, extended: not wanted
  extended.len = 2;
  ASSERT_TRUE(raw.Write(extended));
  can_frame remote{};
  remote.can_id = 0x5B3 | CAN_RTR_FLAG;
  ASSERT_TRUE(raw.Write(remote));
  ASSERT_TRUE(sender.Send(Frame(0x5B3, 8, 2)));  // wanted
  ASSERT_TRUE(sender.Send(Frame(0x5D0, 8, 3)));  // not wanted
  ASSERT_TRUE(sender.Send(Frame(0x5CF, 8, 4)));  // wanted (second filter)

  CanFrame got;
  ASSERT_TRUE(ReceiveWithin(receiver, got));
  EXPECT_EQ(got.id, 0x5B3U);
  ASSERT_TRUE(ReceiveWithin(receiver, got));
  EXPECT_EQ(got.id, 0x5CFU);
  EXPECT_FALSE(ReceiveWithin(receiver, got, 50000000)) << "unexpected id " << got.id;
  EXPECT_EQ(receiver.Stats().rx, 2U);
  EXPECT_EQ(receiver.Stats().rx_ignored, 0U) << "the kernel filtered, not we";
}

TEST(SocketCanVcanTest, ReceiveTimestampsAreKernelRealtimeAndMonotonic) {
  const IdFilter only_this[] = {{0x5E1, 0x7FF}};
  SocketCanBus sender;
  SocketCanBus receiver;
  OPEN_OR_SKIP(sender, OptionsWith(only_this, 1));
  OPEN_OR_SKIP(receiver, OptionsWith(only_this, 1));
  timespec before{};
  clock_gettime(CLOCK_REALTIME, &before);
  constexpr int kFrames = 100;
  for (int i = 0; i < kFrames; ++i)
    ASSERT_TRUE(sender.Send(Frame(0x5E1, 8, static_cast<uint8_t>(i))));
  uint64_t last = 0;
  for (int i = 0; i < kFrames; ++i) {
    CanFrame got;
    ASSERT_TRUE(ReceiveWithin(receiver, got)) << "frame " << i;
    EXPECT_NE(got.rx_timestamp_ns, 0U);
    EXPECT_GE(got.rx_timestamp_ns, last) << "frame " << i;
    last = got.rx_timestamp_ns;
  }
  timespec after{};
  clock_gettime(CLOCK_REALTIME, &after);
  const uint64_t before_ns =
      static_cast<uint64_t>(before.tv_sec) * 1000000000ULL + static_cast<uint64_t>(before.tv_nsec);
  const uint64_t after_ns =
      static_cast<uint64_t>(after.tv_sec) * 1000000000ULL + static_cast<uint64_t>(after.tv_nsec);
  EXPECT_GE(last, before_ns);
  EXPECT_LE(last, after_ns);
}

TEST(SocketCanVcanTest, ReceiveOnAnEmptySocketReturnsFalseAtOnce) {
  const IdFilter nobody_sends_this[] = {{0x5F7, 0x7FF}};
  SocketCanBus bus;
  OPEN_OR_SKIP(bus, OptionsWith(nobody_sends_this, 1));
  CanFrame frame;
  const auto start = Clock::now();
  for (int i = 0; i < 1000; ++i) ASSERT_FALSE(bus.Receive(frame));
  const auto per_call =
      std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - start).count() / 1000;
  EXPECT_LT(per_call, 1000) << "us per empty Receive()";
  EXPECT_FALSE(bus.WaitReadable(0));
}

TEST(SocketCanVcanTest, WaitReadableTimesOutAfterTheGivenTime) {
  const IdFilter nobody_sends_this[] = {{0x5F6, 0x7FF}};
  SocketCanBus bus;
  OPEN_OR_SKIP(bus, OptionsWith(nobody_sends_this, 1));
  const auto start = Clock::now();
  EXPECT_FALSE(bus.WaitReadable(30000000));  // 30 ms
  const auto waited_ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start).count();
  EXPECT_GE(waited_ms, 29);
  EXPECT_LT(waited_ms, 1000);
}

TEST(SocketCanVcanTest, ErrorFramesAreCountedAndNeverReturnedAsData) {
  const IdFilter only_this[] = {{0x5A7, 0x7FF}};
  SocketCanBus bus;
  OPEN_OR_SKIP(bus, OptionsWith(only_this, 1));
  SocketCanBus sender;
  OPEN_OR_SKIP(sender, OptionsWith(only_this, 1));
  RawSocket raw;
  ASSERT_TRUE(raw.Open());
  // vcan has no controller to raise errors: write one as a driver would.
  can_frame error{};
  error.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  error.len = CAN_ERR_DLC;
  error.data[1] = CAN_ERR_CRTL_RX_OVERFLOW;
  if (!raw.Write(error)) GTEST_SKIP() << "kernel refused to send an error frame: " << errno;
  ASSERT_TRUE(sender.Send(Frame(0x5A7, 1, 0)));  // a data frame behind it

  CanFrame got;
  ASSERT_TRUE(ReceiveWithin(bus, got));
  EXPECT_EQ(got.id, 0x5A7U) << "the error frame is not handed out";
  const bus::BusStats stats = bus.Stats();
  EXPECT_EQ(stats.rx_error_frames, 1U);
  EXPECT_EQ(stats.last_error_class, static_cast<uint32_t>(CAN_ERR_CRTL));
  EXPECT_EQ(stats.rx_overruns, 1U) << "controller RX overflow is an overrun";
  EXPECT_EQ(stats.rx, 1U);
}

TEST(SocketCanVcanTest, ErrorFramesAreNotReceivedWhenNotAskedFor) {
  const IdFilter only_this[] = {{0x5A8, 0x7FF}};
  SocketCanBus bus;
  SocketCanOptions options = OptionsWith(only_this, 1);
  options.receive_error_frames = false;
  OPEN_OR_SKIP(bus, options);
  RawSocket raw;
  ASSERT_TRUE(raw.Open());
  can_frame error{};
  error.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  error.len = CAN_ERR_DLC;
  if (!raw.Write(error)) GTEST_SKIP() << "kernel refused to send an error frame: " << errno;
  CanFrame got;
  EXPECT_FALSE(ReceiveWithin(bus, got, 50000000));
  EXPECT_EQ(bus.Stats().rx_error_frames, 0U);
}

TEST(SocketCanVcanTest, SendNeverBlocksAndCountsWhatItCouldNotQueue) {
  const IdFilter nothing_back[] = {{0x5F5, 0x7FF}};
  SocketCanBus bus;
  SocketCanOptions options = OptionsWith(nothing_back, 1);
  options.send_buffer_bytes = 1;  // the kernel rounds up to its minimum
  OPEN_OR_SKIP(bus, options);
  constexpr int kFrames = 10000;
  int refused = 0;
  const auto start = Clock::now();
  for (int i = 0; i < kFrames; ++i) {
    if (!bus.Send(Frame(0x5F4, 8, static_cast<uint8_t>(i)))) ++refused;
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const bus::BusStats stats = bus.Stats();
  EXPECT_EQ(stats.tx + stats.tx_dropped_enobufs, static_cast<uint64_t>(kFrames));
  EXPECT_EQ(stats.tx_dropped_enobufs, static_cast<uint64_t>(refused));
  EXPECT_EQ(stats.tx_errors, 0U);
  EXPECT_LT(seconds, 20.0);
  RecordProperty("refused", refused);
  std::printf("sent %llu, refused (ENOBUFS/EAGAIN) %d, %.3f s\n",
              static_cast<unsigned long long>(stats.tx), refused, seconds);
}

TEST(SocketCanVcanTest, InvalidFramesAreRefusedAndCounted) {
  SocketCanBus bus;
  OPEN_OR_SKIP(bus, OptionsWith(nullptr, 0));
  EXPECT_FALSE(bus.Send(Frame(0x800, 8, 0)));
  EXPECT_FALSE(bus.Send(Frame(0x123, 9, 0)));
  EXPECT_EQ(bus.Stats().tx_errors, 2U);
  EXPECT_EQ(bus.last_send_errno(), EINVAL);
}

TEST(SocketCanVcanTest, FramesTheKernelDroppedForAFullQueueAreCountedAsOverruns) {
  const IdFilter only_this[] = {{0x5E9, 0x7FF}};
  SocketCanBus sender;
  SocketCanBus receiver;
  OPEN_OR_SKIP(sender, OptionsWith(only_this, 1));
  SocketCanOptions small = OptionsWith(only_this, 1);
  small.receive_buffer_bytes = 1;  // the kernel's minimum: a few dozen frames
  OPEN_OR_SKIP(receiver, small);
  constexpr int kFrames = 500;
  for (int i = 0; i < kFrames; ++i) (void)sender.Send(Frame(0x5E9, 8, static_cast<uint8_t>(i)));
  CanFrame got;
  while (ReceiveWithin(receiver, got, 50000000)) {
  }
  // The kernel reports the drop count with the next frame it queues (the
  // count as of that frame's arrival), so one more frame brings it in.
  ASSERT_TRUE(sender.Send(Frame(0x5E9, 8, 0)));
  ASSERT_TRUE(ReceiveWithin(receiver, got));
  const bus::BusStats stats = receiver.Stats();
  EXPECT_GT(stats.rx_overruns, 0U);
  EXPECT_EQ(stats.rx + stats.rx_overruns, sender.Stats().tx);
}

TEST(SocketCanVcanTest, ReopeningAnOpenBusIsRefused) {
  SocketCanBus bus;
  OPEN_OR_SKIP(bus, OptionsWith(nullptr, 0));
  EXPECT_FALSE(bus.Open(OptionsWith(nullptr, 0)).ok());
  EXPECT_EQ(bus.open_error(), SocketCanErrc::kAlreadyOpen);
  bus.Close();
  EXPECT_FALSE(bus.is_open());
}

}  // namespace
}  // namespace hil::host

namespace hil::host {
namespace {

// The lean period: the frame a wait returned is acted on without a
// second (EAGAIN) read, and a Poll of queued frames costs one recvmmsg.
TEST(SocketCanVcanTest, OneSystemCallPerFrameAfterAWaitAndOneBatchPerPoll) {
  const IdFilter only_this[] = {{0x5A3, 0x7FF}};
  SocketCanBus sender;
  SocketCanBus receiver;
  OPEN_OR_SKIP(sender, OptionsWith(only_this, 1));
  OPEN_OR_SKIP(receiver, OptionsWith(only_this, 1));
  constexpr int64_t kWaitNs = 1000000000;
  EXPECT_FALSE(receiver.WaitReadable(1000000));  // sets SO_RCVTIMEO once, times out
  EXPECT_FALSE(receiver.WaitReadable(kWaitNs / 1000));
  CanFrame got;
  for (int i = 0; i < 5; ++i) {  // wait, act on the frame: 1 recvmsg each
    ASSERT_TRUE(sender.Send(Frame(0x5A3, 8, static_cast<uint8_t>(i))));
    const uint64_t before = receiver.system_calls();
    ASSERT_TRUE(receiver.WaitReadable(kWaitNs / 1000));
    ASSERT_TRUE(receiver.Receive(got));
    EXPECT_EQ(got.data[0], static_cast<uint8_t>(i));
    EXPECT_FALSE(receiver.Receive(got)) << "round ends with the frame the wait returned";
    EXPECT_EQ(receiver.system_calls() - before, 1U) << "frame " << i;
  }
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(sender.Send(Frame(0x5A3, 8, static_cast<uint8_t>(10 + i))));
  ::usleep(50000);  // let the three be queued
  const uint64_t before = receiver.system_calls();
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(receiver.Receive(got)) << i;
    EXPECT_EQ(got.data[0], static_cast<uint8_t>(10 + i));
  }
  EXPECT_FALSE(receiver.Receive(got));
  EXPECT_EQ(receiver.system_calls() - before, 1U) << "three queued frames, one recvmmsg";
  const uint64_t idle = receiver.system_calls();
  EXPECT_FALSE(receiver.Receive(got));  // a new round on an empty queue: one call, EAGAIN
  EXPECT_EQ(receiver.system_calls() - idle, 1U);
  EXPECT_EQ(receiver.Stats().rx, 8U);
}

// A receiver that was not scheduled while its peer went on (a VM stall, a
// preempted process) finds a backlog: the wait reads it with the frame that
// ends it (recvmmsg, MSG_WAITFORONE) and a Poll hands all of it out, newest
// last, in ceil(n / batch) calls; never one stale frame per period.
TEST(SocketCanVcanTest, AWaitOnABacklogReadsItWholeNotOneFramePerWait) {
  const IdFilter only_this[] = {{0x5A4, 0x7FF}};
  SocketCanBus sender;
  SocketCanBus receiver;
  OPEN_OR_SKIP(sender, OptionsWith(only_this, 1));
  OPEN_OR_SKIP(receiver, OptionsWith(only_this, 1));
  constexpr int kBacklog = 40;  // 40 ms of States at 1 kHz
  for (int i = 0; i < kBacklog; ++i) {
    ASSERT_TRUE(sender.Send(Frame(0x5A4, 8, static_cast<uint8_t>(i))));
  }
  ::usleep(50000);  // let them all be queued
  const uint64_t before = receiver.system_calls();
  ASSERT_TRUE(receiver.WaitReadable(1000000000));
  const uint64_t after_wait = receiver.system_calls();
  CanFrame got;
  int n = 0;
  while (receiver.Receive(got)) {
    EXPECT_EQ(got.data[0], static_cast<uint8_t>(n)) << "in order";
    ++n;
  }
  EXPECT_EQ(n, kBacklog) << "one wait and one Poll take the whole backlog";
  // setsockopt(SO_RCVTIMEO) once, then 16 + 16 + 8 frames: three recvmmsg.
  EXPECT_LE(after_wait - before, 2U);
  EXPECT_EQ(receiver.system_calls() - before, (after_wait - before) + 2U);
  EXPECT_FALSE(receiver.WaitReadable(1000000)) << "nothing left behind";
}

}  // namespace
}  // namespace hil::host
