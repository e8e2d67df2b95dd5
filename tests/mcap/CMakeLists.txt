# MCAP records (common/host/mcap_writer, hil-to-mcap): the writer's invariants,
# and a run's MCAP read back by @mcap/core (npm, tools/web).
hil_add_gtest(mcap_writer_test SOURCES mcap_writer_test.cpp LIBS hil_mcap LABELS unit)
add_test(NAME mcap_read_back_by_mcap_core_and_cut_file
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap_read_test.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(mcap_read_back_by_mcap_core_and_cut_file PROPERTIES
  LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 300)
