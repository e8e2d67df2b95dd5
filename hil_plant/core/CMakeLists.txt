# The plant emulator, run records and the in-process closed loop.
add_library(hil_plant_core STATIC run_log.cpp run_output.cpp)
target_include_directories(hil_plant_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hil_plant_core PUBLIC hil_common hil_config hil_host
                      PRIVATE hil_warnings)
