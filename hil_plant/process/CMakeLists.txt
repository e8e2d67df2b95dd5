# hil-plant: the plant emulator process on SocketCAN. Uses hil_plant/emulator, hil_plant/run,
# common/ and common/host only: never firmware/ (tests/architecture).
#   plant_node.*     the node on a CanBus (unit-tested over the in-memory bus)
#   plant_process.*  the process: load, bus, wait, loop, run directory, exit code
#   hil_plant_main   its command line only
add_library(hil_plant_node STATIC plant_node.cpp plant_process.cpp)
target_link_libraries(hil_plant_node PUBLIC hil_plant_run hil_host PRIVATE hil_fmu hil_warnings)

# build/host/bin/hil-plant
add_executable(hil-plant hil_plant_main.cpp)
target_link_libraries(hil-plant PRIVATE hil_plant_node hil_host hil_warnings)
set_target_properties(hil-plant PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
