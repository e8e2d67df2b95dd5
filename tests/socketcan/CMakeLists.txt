# SocketCAN transport (common/host/socketcan_bus.hpp).
# socketcan_open_test runs anywhere (error values, closed bus); the vcan tests
# need a vcan0: tools/vcan exec -- build/host/tests/socketcan/socketcan_vcan_test
# (they skip without one, or fail if HIL_REQUIRE_VCAN=1).
hil_add_gtest(socketcan_open_test
  SOURCES socketcan_open_test.cpp
  LABELS unit
  LIBS hil_host)

hil_add_gtest(socketcan_vcan_test
  SOURCES socketcan_vcan_test.cpp
  LABELS vcan
  LIBS hil_host)
