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
