// Proves the vcan0 bench works: two PF_CAN raw sockets on vcan0, a frame sent on one
// arrives on the other with its data intact, and a CAN_RAW_FILTER on the receiver makes
// the kernel drop frames with other ids. Needs vcan0: run via `tools/vcan exec -- ...`
// or `tools/internal/ctest-vcan build/host` (User-Mode Linux where the host kernel has no CAN).
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include <gtest/gtest.h>

namespace {

constexpr const char* kInterface = "vcan0";
constexpr int kReceiveTimeout_ms = 1000;

constexpr const char* kHowToRun =
    "This test needs SocketCAN (PF_CAN) and vcan0. Run it through the vcan runner: "
    "`tools/vcan exec -- <test binary>` or `tools/internal/ctest-vcan build/host` (boots "
    "User-Mode Linux with vcan0 where the host kernel has no CAN).";

// Owns one raw CAN socket bound to an interface.
class RawCanSocket {
 public:
  RawCanSocket() = default;
  RawCanSocket(const RawCanSocket&) = delete;
  RawCanSocket& operator=(const RawCanSocket&) = delete;
  ~RawCanSocket() {
    if (fd_ >= 0) ::close(fd_);
  }

  // Empty string on success, else a description of what failed.
  std::string Open(const char* interface) {
    fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (fd_ < 0) {
      const int err = errno;
      std::string msg = std::string("socket(PF_CAN, SOCK_RAW, CAN_RAW): ") + std::strerror(err);
      if (err == EAFNOSUPPORT) msg += ". The kernel has no CAN support.";
      return msg + " " + kHowToRun;
    }
    const unsigned int index = ::if_nametoindex(interface);
    if (index == 0) {
      return std::string("if_nametoindex(") + interface + "): " + std::strerror(errno) + ". " +
             kHowToRun;
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(index);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
      return std::string("bind(") + interface + "): " + std::strerror(errno);
    }
    return {};
  }

  bool SetFilter(canid_t id, canid_t mask) {
    can_filter filter{};
    filter.can_id = id;
    filter.can_mask = mask;
    return ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof(filter)) == 0;
  }

  bool Send(const can_frame& frame) {
    return ::write(fd_, &frame, sizeof(frame)) == static_cast<ssize_t>(sizeof(frame));
  }

  // True if a frame arrived within timeout_ms.
  bool Receive(can_frame* frame, int timeout_ms) {
    pollfd pfd{};
    pfd.fd = fd_;
    pfd.events = POLLIN;
    if (::poll(&pfd, 1, timeout_ms) != 1) return false;
    return ::read(fd_, frame, sizeof(*frame)) == static_cast<ssize_t>(sizeof(*frame));
  }

 private:
  int fd_ = -1;
};

can_frame MakeFrame(canid_t id, std::initializer_list<unsigned char> data) {
  can_frame frame{};
  frame.can_id = id;
  frame.can_dlc = static_cast<unsigned char>(data.size());
  std::memcpy(frame.data, data.begin(), data.size());
  return frame;
}

class RawCanPing : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string tx_error = tx_.Open(kInterface);
    ASSERT_TRUE(tx_error.empty()) << tx_error;
    const std::string rx_error = rx_.Open(kInterface);
    ASSERT_TRUE(rx_error.empty()) << rx_error;
  }

  RawCanSocket tx_;
  RawCanSocket rx_;
};

TEST_F(RawCanPing, FrameSentOnOneSocketArrivesOnTheOtherWithItsData) {
  const can_frame sent = MakeFrame(0x123, {0xDE, 0xAD, 0xBE, 0xEF, 0x01, 0x02, 0x03, 0x04});
  ASSERT_TRUE(tx_.Send(sent)) << std::strerror(errno);

  can_frame received{};
  ASSERT_TRUE(rx_.Receive(&received, kReceiveTimeout_ms)) << "no frame within 1 s";
  EXPECT_EQ(received.can_id, sent.can_id);
  ASSERT_EQ(received.can_dlc, sent.can_dlc);
  EXPECT_EQ(0, std::memcmp(received.data, sent.data, sent.can_dlc));
}

TEST_F(RawCanPing, ReceiveFilterDropsFramesWithOtherIds) {
  ASSERT_TRUE(rx_.SetFilter(0x200, CAN_SFF_MASK)) << std::strerror(errno);

  ASSERT_TRUE(tx_.Send(MakeFrame(0x201, {0x11}))) << std::strerror(errno);
  ASSERT_TRUE(tx_.Send(MakeFrame(0x200, {0x22, 0x33}))) << std::strerror(errno);

  // The kernel keeps frame order per interface: had 0x201 passed the filter it would
  // arrive first.
  can_frame received{};
  ASSERT_TRUE(rx_.Receive(&received, kReceiveTimeout_ms)) << "matching frame 0x200 not received";
  EXPECT_EQ(received.can_id, 0x200u);
  ASSERT_EQ(received.can_dlc, 2);
  EXPECT_EQ(received.data[0], 0x22);
  EXPECT_EQ(received.data[1], 0x33);
  EXPECT_FALSE(rx_.Receive(&received, 100)) << "filtered id 0x" << std::hex << received.can_id
                                            << " was delivered";
}

}  // namespace
