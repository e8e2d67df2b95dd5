// bus::SlcanBus (application role, as the PIL firmware runs it) against the
// real can-utils slcanpty on vcan0: the open handshake, frames both ways, and
// a malformed line refused by slcanpty without anything reaching vcan0.
// Needs vcan0 and slcanpty: `tools/internal/ctest-vcan build/host -R Slcanpty`.
#include <fcntl.h>
#include <linux/can.h>
#include <net/if.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "common/bus/slcan_bus.hpp"

namespace hil::bus {
namespace {

std::int64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// The master side of a pty as a SerialPort; the slave is what slcanpty opens.
class PtySerialPort final : public SerialPort {
 public:
  PtySerialPort() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) return;
    slave_path_ = ::ptsname(master_);
    // Hold the slave open (raw) so the line never hangs up between users.
    slave_ = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY);
    termios t{};
    if (slave_ >= 0 && ::tcgetattr(slave_, &t) == 0) {
      ::cfmakeraw(&t);
      (void)::tcsetattr(slave_, TCSANOW, &t);
    }
  }
  ~PtySerialPort() {
    if (slave_ >= 0) ::close(slave_);
    if (master_ >= 0) ::close(master_);
  }
  bool ok() const { return master_ >= 0 && slave_ >= 0; }
  const std::string& slave_path() const { return slave_path_; }
  void WriteRaw(const std::string& s) { ASSERT_EQ(::write(master_, s.data(), s.size()), static_cast<ssize_t>(s.size())); }

 private:
  std::size_t DoRead(std::uint8_t* out, std::size_t capacity) override {
    const ssize_t n = ::read(master_, out, capacity);
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  }
  std::size_t DoWrite(const std::uint8_t* bytes, std::size_t count) override {
    const ssize_t n = ::write(master_, bytes, count);
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  }
  bool DoWaitReadable(std::int64_t timeout_ns) override {
    pollfd p{master_, POLLIN, 0};
    const int ms = timeout_ns < 0 ? -1 : static_cast<int>(timeout_ns / 1'000'000);
    return ::poll(&p, 1, ms) == 1 && (p.revents & POLLIN) != 0;
  }

  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
};

class SlcanptyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(port_.ok()) << "no pty: " << std::strerror(errno);
    can_ = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    ASSERT_GE(can_, 0) << "no PF_CAN: run through tools/internal/ctest-vcan";
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(::if_nametoindex("vcan0"));
    ASSERT_NE(addr.can_ifindex, 0) << "no vcan0";
    ASSERT_EQ(::bind(can_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
    // slcanpty ends when its standard input becomes readable: give it a pipe
    // that stays silent until TearDown closes it.
    int in[2];
    ASSERT_EQ(::pipe(in), 0);
    child_ = ::fork();
    ASSERT_GE(child_, 0);
    if (child_ == 0) {
      ::dup2(in[0], 0);
      ::close(in[1]);
      ::execlp("slcanpty", "slcanpty", port_.slave_path().c_str(), "vcan0",
               static_cast<char*>(nullptr));
      std::_Exit(127);
    }
    ::close(in[0]);
    stdin_ = in[1];
    // Open the channel as the PIL firmware does: S8, O, repeated until acked.
    const std::int64_t deadline = NowNs() + 5'000'000'000;
    while (!bus_.IsOpen() && NowNs() < deadline) {
      bus_.Service(static_cast<std::uint64_t>(NowNs()));
      (void)port_.WaitReadable(10'000'000);
    }
    ASSERT_TRUE(bus_.IsOpen()) << "slcanpty never acknowledged S8 / O";
  }
  void TearDown() override {
    if (stdin_ >= 0) ::close(stdin_);
    if (child_ > 0) {
      ::kill(child_, SIGTERM);
      ::waitpid(child_, nullptr, 0);
    }
    if (can_ >= 0) ::close(can_);
  }

  bool ReceiveCan(can_frame& f, int timeout_ms) {
    pollfd p{can_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) != 1) return false;
    return ::read(can_, &f, sizeof(f)) == static_cast<ssize_t>(sizeof(f));
  }

  PtySerialPort port_;
  SlcanBus<16> bus_{port_, SlcanConfig{SlcanRole::kApplication, 8, 100'000'000}};
  int can_ = -1;
  int stdin_ = -1;
  pid_t child_ = -1;
};

TEST_F(SlcanptyTest, AFrameSentOnTheLineArrivesOnVcan0) {
  protocol::CanFrame f;
  f.id = 0x123;
  f.dlc = 3;
  f.data = {0xDE, 0xAD, 0x01};
  ASSERT_TRUE(bus_.Send(f));
  can_frame got{};
  ASSERT_TRUE(ReceiveCan(got, 2000)) << "nothing on vcan0";
  EXPECT_EQ(got.can_id, 0x123U);
  ASSERT_EQ(got.can_dlc, 3);
  EXPECT_EQ(got.data[0], 0xDE);
  EXPECT_EQ(got.data[2], 0x01);
}

TEST_F(SlcanptyTest, AFrameOnVcan0ArrivesOnTheLine) {
  can_frame out{};
  out.can_id = 0x456;
  out.can_dlc = 8;
  for (int i = 0; i < 8; ++i) out.data[i] = static_cast<std::uint8_t>(0xF0 + i);
  // Sent again every 200 ms: when S8 was repeated before slcanpty started
  // (fork + exec under UML is slow), the second S8's ack is taken for O's and
  // the channel opens one line later than IsOpen() says; slcanpty drops what
  // arrives on vcan0 before its O (the plant's protocol re-sends the same way).
  protocol::CanFrame got;
  const std::int64_t deadline = NowNs() + 2'000'000'000;
  bool received = false;
  int sent = 0;
  while (!received && NowNs() < deadline) {
    ASSERT_EQ(::write(can_, &out, sizeof(out)), static_cast<ssize_t>(sizeof(out)));
    ++sent;
    for (int i = 0; i < 4 && !received; ++i) {
      (void)bus_.WaitReadable(50'000'000);
      received = bus_.Receive(got);
    }
  }
  EXPECT_LE(sent, 2) << "more than one frame lost after the open";
  ASSERT_TRUE(received) << "nothing from slcanpty";
  EXPECT_EQ(got.id, 0x456U);
  ASSERT_EQ(got.dlc, 8);
  EXPECT_EQ(got.data[7], 0xF7);
  EXPECT_EQ(bus_.slcan_stats().malformed_lines, 0U);
}

TEST_F(SlcanptyTest, AMalformedLineIsNackedAndNeverReachesVcan0) {
  const auto nacks = bus_.slcan_stats().nacks_rx;
  port_.WriteRaw("t1233AABB\r");  // dlc 3, two bytes
  const std::int64_t deadline = NowNs() + 2'000'000'000;
  while (bus_.slcan_stats().nacks_rx == nacks && NowNs() < deadline) {
    (void)bus_.WaitReadable(50'000'000);
  }
  EXPECT_EQ(bus_.slcan_stats().nacks_rx, nacks + 1) << "slcanpty did not refuse it";
  can_frame got{};
  EXPECT_FALSE(ReceiveCan(got, 200)) << "a malformed line reached vcan0 as 0x" << std::hex
                                     << got.can_id;
}

}  // namespace
}  // namespace hil::bus
