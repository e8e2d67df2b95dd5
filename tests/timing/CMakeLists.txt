# tests/timing/: the periodic task's timing.
#  - loop_timing_test (unit): histogram quantiles, the skip policy on a fake
#    clock, the safe-state rule, the round-trip meter.
#  - vcan-pingpong (build/host/bin): raw vcan round trip between two processes,
#    the transport's floor (tools/bench-loop runs it).
#  - timing_vcan (vcan): 1 kHz firmware (--trigger timer) + plant with --rt against
#    cyclictest in the same UML boot; gates in tools/internal/timing-check.
hil_add_gtest(loop_timing_test SOURCES loop_timing_test.cpp LABELS unit LIBS hil_firmware_app)

add_executable(vcan-pingpong vcan_pingpong.cpp)
target_link_libraries(vcan-pingpong PRIVATE hil_warnings)
set_target_properties(vcan-pingpong PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_test(NAME timing_vcan_realtime_1khz
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/timing_vcan_test.sh ${PROJECT_SOURCE_DIR}
          ${PROJECT_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/timing_vcan_out)
set_tests_properties(timing_vcan_realtime_1khz PROPERTIES
  LABELS vcan TIMEOUT 240)

# The 1 % overrun gate, live (no skip): the event-triggered SP-SD run of
# hil_realtime_example2_spsd_z00_60s (tests/hil): States not answered before the next
# was due <= 1 % of the periods.
add_test(NAME timing_vcan_overruns_within_1pct
  COMMAND ${PROJECT_SOURCE_DIR}/tools/realtime-report
          ${PROJECT_BINARY_DIR}/tests/hil/realtime_out/spsd --max-overrun 0.01)
set_tests_properties(timing_vcan_overruns_within_1pct PROPERTIES
  LABELS vcan TIMEOUT 60 DEPENDS hil_realtime_example2_spsd_z00_60s)
