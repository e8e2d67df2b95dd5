# The control task's bus interface (common/bus/can_bus.hpp) and its
# in-process implementation (common/bus/memory_bus.hpp).
find_package(Threads REQUIRED)
hil_add_gtest(memory_bus_test
  SOURCES memory_bus_test.cpp
  LABELS unit
  LIBS hil_firmware_app Threads::Threads)

# SLCAN (CAN over a serial line): the line codec and bus::SlcanBus over a fake UART.
hil_add_gtest(slcan_bus_test
  SOURCES slcan_bus_test.cpp
  LABELS unit
  LIBS hil_firmware_app hil_alloc_counter)
