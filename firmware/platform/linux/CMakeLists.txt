# firmware/platform/linux: the hil-firmware process (the control task on
# SocketCAN, lockstep or real time). Host plumbing comes from common/host.

# build/host/bin/hil-firmware
add_executable(hil-firmware hil_firmware_main.cpp)
target_link_libraries(hil-firmware PRIVATE hil_firmware_app hil_host hil_alloc_counter
                      hil_config hil_warnings)
set_target_properties(hil-firmware PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
