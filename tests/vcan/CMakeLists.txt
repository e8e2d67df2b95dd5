# Tests that need a real SocketCAN vcan0. Run them through tools/vcan exec (or
# tools/internal/ctest-vcan BUILD_DIR), which boots User-Mode Linux where the host kernel has no CAN.
hil_add_gtest(raw_can_ping_test SOURCES raw_can_ping_test.cpp LABELS vcan)
# bus::SlcanBus against can-utils' slcanpty bridging a pty and vcan0.
hil_add_gtest(slcanpty_test SOURCES slcanpty_test.cpp LABELS vcan LIBS hil_common)
