# Link faults without vcan0: E2E state machine, Command binding and limit,
# RunControl nonce, every single-bit flip detected, duplicates, the seeded
# fault stage and hil-sim's loop through it, the plant's supervision.
hil_add_gtest(link_faults_test
  SOURCES link_faults_test.cpp
  LABELS unit
  LIBS hil_plant_node hil_sim_lib)
target_compile_definitions(link_faults_test PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
