# hil-sim: the one-process closed loop. A named composition point: it links
# the firmware's control task (firmware/app) and the plant (hil_plant/core)
# over the in-memory bus.
add_library(hil_sim_lib STATIC scalar_dispatch.cpp)
target_link_libraries(hil_sim_lib PUBLIC hil_plant_core hil_firmware_app PRIVATE hil_warnings)

# build/host/bin/hil-sim
add_executable(hil-sim hil_sim_main.cpp)
target_link_libraries(hil-sim PRIVATE hil_sim_lib hil_warnings)
set_target_properties(hil-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# build/host/bin/hil-scenario-header: the MCU images' scenario header, written
# from the loader's validated scenario. Also a composition point: the
# controller side through config::LawConfigFor, the plant side through
# plant::PlantConfigFor. The MCU tree runs it (HIL_SCENARIO_HEADER_TOOL).
add_executable(hil-scenario-header scenario_header_main.cpp)
target_link_libraries(hil-scenario-header PRIVATE hil_plant_core hil_config hil_host hil_warnings)
set_target_properties(hil-scenario-header PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The sweep: spec parsing and expansion, the worker pool, shards and merge
# (docs/sweep.md); build/host/bin/hil-sweep runs it in process or on Slurm.
add_library(hil_sweep_lib STATIC sweep_spec.cpp sweep_table.cpp)
target_link_libraries(hil_sweep_lib PUBLIC hil_sim_lib hil_config PRIVATE hil_warnings)
find_package(Threads REQUIRED)
target_link_libraries(hil_sweep_lib PUBLIC Threads::Threads)
add_executable(hil-sweep hil_sweep_main.cpp)
target_link_libraries(hil-sweep PRIVATE hil_sweep_lib hil_host hil_warnings)
set_target_properties(hil-sweep PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
