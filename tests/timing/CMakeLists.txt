# tests/timing/: the periodic task's timing (issue 5).
#  - loop_timing_test (unit): histogram quantiles, the skip policy on a fake
#    clock, the safe-state rule, the round-trip meter.
#  - vcan-pingpong (build/host/bin): raw vcan round trip between two processes,
#    the transport's floor (tools/bench-loop runs it).
#  - timing_vcan (vcan): 1 kHz firmware + plant with --rt against cyclictest in
#    the same UML boot; gates in tools/internal/timing-check.
hil_add_gtest(loop_timing_test SOURCES loop_timing_test.cpp LABELS unit LIBS hil_firmware_app)

add_executable(vcan-pingpong vcan_pingpong.cpp)
target_link_libraries(vcan-pingpong PRIVATE hil_warnings)
set_target_properties(vcan-pingpong PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_test(NAME timing_vcan_realtime_1khz
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/timing_vcan_test.sh ${PROJECT_SOURCE_DIR}
          ${PROJECT_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/timing_vcan_out)
set_tests_properties(timing_vcan_realtime_1khz PROPERTIES
  LABELS vcan TIMEOUT 240)

# The 1 % overrun gate, on the run above: skipped (exit 77, with the reason) when
# even an ideal loop with this task's compute would overrun > 0.5 % here (UML).
add_test(NAME timing_vcan_overruns_within_1pct
  COMMAND ${PROJECT_SOURCE_DIR}/tools/internal/timing-check
          ${CMAKE_CURRENT_BINARY_DIR}/timing_vcan_out --overrun-gate --quiet)
set_tests_properties(timing_vcan_overruns_within_1pct PROPERTIES
  LABELS vcan TIMEOUT 60 SKIP_RETURN_CODE 77 DEPENDS timing_vcan_realtime_1khz)
