# Tests that need a real SocketCAN vcan0. Run them through tools/vcan exec (or
# tools/internal/ctest-vcan BUILD_DIR), which boots User-Mode Linux where the host kernel has no CAN.
hil_add_gtest(raw_can_ping_test SOURCES raw_can_ping_test.cpp LABELS vcan)
# bus::SlcanBus against can-utils' slcanpty bridging a pty and vcan0.
hil_add_gtest(slcanpty_test SOURCES slcanpty_test.cpp LABELS vcan LIBS hil_common)

# tools/internal/can-record (tools/run-hil's bus recorder) survives vcan0 down and up.
add_test(NAME can_record_survives_interface_down_up
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/can_record_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(can_record_survives_interface_down_up PROPERTIES LABELS vcan TIMEOUT 60)
