# tests/design/: the design checker (eq. (7), input bound, sampling warnings).
hil_add_gtest(design_unit_test
  SOURCES design_check_test.cpp
  LABELS unit
  LIBS hil_common hil_plant_core)
target_compile_definitions(design_unit_test PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
