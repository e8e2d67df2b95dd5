# firmware/platform/linux: the Linux build of the firmware's platform layer
# (SocketCAN bus; clock, RT setup and the hil-firmware main are added here).

add_library(hil_socketcan STATIC socketcan_bus.cpp)
target_link_libraries(hil_socketcan PUBLIC hil_common hil_firmware_app PRIVATE hil_warnings)

# Real-time setup, clock and the allocation counter for the Linux task.
add_library(hil_linux_rt STATIC rt_setup.cpp)
target_link_libraries(hil_linux_rt PUBLIC hil_firmware_app PRIVATE hil_warnings)

# Linking this replaces operator new and wraps malloc/calloc/realloc so the
# process can count its heap allocations (tests and hil-firmware use it).
add_library(hil_alloc_counter STATIC alloc_counter.cpp)
target_link_libraries(hil_alloc_counter PUBLIC hil_firmware_app PRIVATE hil_warnings)
target_link_options(hil_alloc_counter INTERFACE
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)

# build/host/bin/hil-firmware
add_executable(hil-firmware hil_firmware_main.cpp)
target_link_libraries(hil-firmware PRIVATE hil_socketcan hil_linux_rt hil_alloc_counter
                      hil_config hil_plant_core hil_warnings)
set_target_properties(hil-firmware PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
