hil_add_gtest(control_task_test SOURCES control_task_test.cpp
              LIBS hil_plant_run hil_config hil_alloc_counter)
target_compile_definitions(control_task_test PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
