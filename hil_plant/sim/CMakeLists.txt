add_library(hil_sim_lib STATIC scalar_dispatch.cpp)
target_link_libraries(hil_sim_lib PUBLIC hil_plant_core PRIVATE hil_warnings)

# build/host/hil_plant/sim/hil-sim
add_executable(hil-sim hil_sim_main.cpp)
target_link_libraries(hil-sim PRIVATE hil_sim_lib hil_warnings)
set_target_properties(hil-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
