# hil-test: HIL test files (docs/hil_test.md) parsed and validated on the
# TOML layer, run in one mode (hil-sim in process-parallel; tools/run-hil over
# vcan0), checks judged on the run directories, JUnit XML and an HTML report.
add_library(hil_test_runner STATIC test_file.cpp scenario_edit.cpp checks.cpp report.cpp
            runner.cpp)
target_link_libraries(hil_test_runner PUBLIC hil_plant_run hil_config hil_host
                      PRIVATE hil_warnings)
find_package(Threads REQUIRED)
target_link_libraries(hil_test_runner PUBLIC Threads::Threads)

# build/host/bin/hil-test
add_executable(hil-test hil_test_main.cpp)
target_link_libraries(hil-test PRIVATE hil_test_runner hil_warnings)
target_compile_definitions(hil-test PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(hil-test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
