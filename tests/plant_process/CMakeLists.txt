# tests/plant_process/: hil-plant's node over the in-memory bus against the
# firmware's ControlTask (no vcan0): lockstep bits, re-sends, timeouts.
hil_add_gtest(plant_node_test
  SOURCES plant_node_test.cpp
  LABELS unit
  LIBS hil_plant_node hil_sim_lib)
target_compile_definitions(plant_node_test PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
