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
  const SocketCanError error = bus.Open(options);
  ASSERT_FALSE(error.ok());
  EXPECT_FALSE(bus.is_open());
  const std::string message = error.what();
  if (error.code == SocketCanErrc::kNoCanSupport) {
    EXPECT_EQ(error.sys_errno, EAFNOSUPPORT) << message;
    EXPECT_NE(message.find("this kernel has no CAN"), std::string::npos) << message;
    EXPECT_NE(message.find("tools/vcan"), std::string::npos) << message;
  } else {
    EXPECT_EQ(error.code, SocketCanErrc::kNoSuchInterface) << message;
    EXPECT_EQ(error.sys_errno, ENODEV) << message;
    EXPECT_NE(message.find("nosuchcan7"), std::string::npos) << message;
  }
}

TEST(SocketCanOpenTest, NonCanInterfaceIsRefused) {
  SocketCanBus bus;
  SocketCanOptions options;
  options.interface = "lo";
  const SocketCanError error = bus.Open(options);
  ASSERT_FALSE(error.ok());
  if (error.code == SocketCanErrc::kNoCanSupport) GTEST_SKIP() << error.what();
  EXPECT_EQ(error.code, SocketCanErrc::kNotCanInterface) << error.what();
}

TEST(SocketCanOpenTest, BadArgumentsAreRefusedBeforeAnySocket) {
  SocketCanBus bus;
  SocketCanOptions options;
  options.interface = "";
  EXPECT_EQ(bus.Open(options).code, SocketCanErrc::kBadArgument);
  options.interface = "a_name_longer_than_ifnamsiz";
  EXPECT_EQ(bus.Open(options).code, SocketCanErrc::kBadArgument);
  options.interface = "vcan0";
  options.filter_count = SocketCanBus::kMaxFilters + 1;
  bus::IdFilter filters[SocketCanBus::kMaxFilters + 1] = {};
  options.filters = filters;
  const SocketCanError error = bus.Open(options);
  EXPECT_EQ(error.code, SocketCanErrc::kBadArgument);
  EXPECT_STRNE(error.what(), "");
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
