# tests/design/: the design checker (Assumptions 1-4, eq. (7), input bounds,
# sampling warnings), its --check output, and the sampling calibration.
hil_add_gtest(design_unit_test
  SOURCES design_check_test.cpp
  LABELS unit
  LIBS hil_common hil_design hil_plant_run)
target_compile_definitions(design_unit_test PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Runs hil-sim's engine in-process and the hil-sim binary (--check, --json).
hil_add_gtest(design_run_test
  SOURCES design_run_test.cpp
  LABELS unit
  LIBS hil_sim_lib)
hil_add_gtest(design_calibration_test
  SOURCES sampling_calibration_test.cpp
  LABELS slow
  LIBS hil_sim_lib)
foreach(_t design_run_test design_calibration_test)
  target_compile_definitions(${_t} PRIVATE
    HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HIL_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/data/reference"
    HIL_SIM_PATH="$<TARGET_FILE:hil-sim>")
  add_dependencies(${_t} hil-sim)
endforeach()
