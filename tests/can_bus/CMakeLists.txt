# The control task's bus interface (common/bus/can_bus.hpp) and its
# in-process implementation (common/bus/memory_bus.hpp).
find_package(Threads REQUIRED)
hil_add_gtest(memory_bus_test
  SOURCES memory_bus_test.cpp
  LABELS unit
  LIBS hil_firmware_app Threads::Threads)
