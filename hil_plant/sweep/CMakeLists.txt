# The sweep: spec parsing and expansion, the worker pool, shards and merge
# (docs/sweep.md); build/host/bin/hil-sweep runs it in process or on Slurm.
add_library(hil_sweep_lib STATIC sweep_spec.cpp sweep_table.cpp)
target_link_libraries(hil_sweep_lib PUBLIC hil_sim_lib hil_config hil_fmu PRIVATE hil_warnings)
find_package(Threads REQUIRED)
target_link_libraries(hil_sweep_lib PUBLIC Threads::Threads)
add_executable(hil-sweep hil_sweep_main.cpp)
target_link_libraries(hil-sweep PRIVATE hil_sweep_lib hil_host hil_warnings)
set_target_properties(hil-sweep PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
