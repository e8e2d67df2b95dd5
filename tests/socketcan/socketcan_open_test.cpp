// SocketCanBus::Open error values and the closed-bus behaviour; runs on any
// Linux kernel, with or without CAN.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "common/host/socketcan_bus.hpp"

namespace hil::host {
namespace {

using protocol::CanFrame;

TEST(SocketCanOpenTest, MissingInterfaceOrMissingCanGivesAClearMessage) {
  SocketCanBus bus;
  SocketCanOptions options;
  options.interface = "nosuchcan7";
  const Status error = bus.Open(options);
  ASSERT_FALSE(error.ok());
  EXPECT_FALSE(bus.is_open());
  const std::string message = error.Message();
  if (bus.open_error() == SocketCanErrc::kNoCanSupport) {
    EXPECT_EQ(bus.open_errno(), EAFNOSUPPORT) << message;
    EXPECT_NE(message.find("this kernel has no CAN"), std::string::npos) << message;
    EXPECT_NE(message.find("tools/vcan"), std::string::npos) << message;
  } else {
    EXPECT_EQ(bus.open_error(), SocketCanErrc::kNoSuchInterface) << message;
    EXPECT_EQ(bus.open_errno(), ENODEV) << message;
    EXPECT_NE(message.find("nosuchcan7"), std::string::npos) << message;
  }
}

TEST(SocketCanOpenTest, NonCanInterfaceIsRefused) {
  SocketCanBus bus;
  SocketCanOptions options;
  options.interface = "lo";
  const Status error = bus.Open(options);
  ASSERT_FALSE(error.ok());
  if (bus.open_error() == SocketCanErrc::kNoCanSupport) GTEST_SKIP() << error.Message();
  EXPECT_EQ(bus.open_error(), SocketCanErrc::kNotCanInterface) << error.Message();
}

TEST(SocketCanOpenTest, BadArgumentsAreRefusedBeforeAnySocket) {
  SocketCanBus bus;
  SocketCanOptions options;
  options.interface = "";
  EXPECT_FALSE(bus.Open(options).ok());
  EXPECT_EQ(bus.open_error(), SocketCanErrc::kBadArgument);
  options.interface = "a_name_longer_than_ifnamsiz";
  EXPECT_FALSE(bus.Open(options).ok());
  EXPECT_EQ(bus.open_error(), SocketCanErrc::kBadArgument);
  options.interface = "vcan0";
  options.filter_count = SocketCanBus::kMaxFilters + 1;
  bus::IdFilter filters[SocketCanBus::kMaxFilters + 1] = {};
  options.filters = filters;
  const Status error = bus.Open(options);
  EXPECT_EQ(bus.open_error(), SocketCanErrc::kBadArgument);
  EXPECT_NE(error.Message(), "");
}

TEST(SocketCanOpenTest, ClosedBusNeitherReceivesNorSendsAndCountsTheFailedSend) {
  SocketCanBus bus;
  CanFrame frame;
  EXPECT_FALSE(bus.Receive(frame));
  EXPECT_FALSE(bus.Send(frame));
  EXPECT_FALSE(bus.WaitReadable(0));
  EXPECT_EQ(bus.Stats().tx_errors, 1U);
  EXPECT_EQ(bus.last_send_errno(), EBADF);
}

TEST(SocketCanOpenTest, ErrorCodesHaveNames) {
  EXPECT_STREQ(ToString(SocketCanErrc::kInterfaceDown), "interface down");
}

}  // namespace
}  // namespace hil::host
