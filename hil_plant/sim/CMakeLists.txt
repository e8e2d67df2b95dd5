# hil-sim: the one-process closed loop. A named composition point: it links
# the firmware's control task (firmware/app) and the plant (hil_plant/emulator, hil_plant/run)
# over the in-memory bus.
add_library(hil_sim_lib STATIC scalar_dispatch.cpp)
target_link_libraries(hil_sim_lib PUBLIC hil_plant_run hil_firmware_app PRIVATE hil_warnings)

# build/host/bin/hil-sim
add_executable(hil-sim hil_sim_main.cpp)
target_link_libraries(hil-sim PRIVATE hil_sim_lib hil_fmu hil_warnings)
set_target_properties(hil-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
