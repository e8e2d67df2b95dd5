# tests/config/: scenario loader values and errors, and hil-sim's exit code
# and no-output behaviour on a bad file.
hil_add_gtest(config_unit_test
  SOURCES scenario_test.cpp
  LABELS unit
  LIBS hil_config)
target_compile_definitions(config_unit_test PRIVATE
  HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HIL_SIM_PATH="$<TARGET_FILE:hil-sim>")
add_dependencies(config_unit_test hil-sim)
