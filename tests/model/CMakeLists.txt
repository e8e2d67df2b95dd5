# tests/model/: Δ schedule (Assumption 3), RK4, the plant emulator's period
# splitting, references (Assumption 4).
hil_add_gtest(model_unit_test
  SOURCES fault_schedule_test.cpp plant_test.cpp reference_test.cpp reference_profiles_test.cpp
    sensor_fault_test.cpp
  LABELS unit
  LIBS hil_common hil_plant_run)

hil_add_gtest(plant_allocation_test
  SOURCES plant_allocation_test.cpp
  LABELS unit
  LIBS hil_plant_run hil_alloc_counter)

# Each [fault.sensor] kind in hil-sim's closed loop (scenarios/stimuli/):
# what the firmware detects within what latency, or what happens instead.
hil_add_gtest(sensor_fault_closed_loop_test
  SOURCES sensor_fault_closed_loop_test.cpp
  LABELS unit
  LIBS hil_sim_lib)
target_compile_definitions(sensor_fault_closed_loop_test PRIVATE
  HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
