# firmware/platform/linux: the Linux build of the firmware's platform layer
# (SocketCAN bus; clock, RT setup and the hil-firmware main are added here).

add_library(hil_socketcan STATIC socketcan_bus.cpp)
target_link_libraries(hil_socketcan PUBLIC hil_common hil_firmware_app PRIVATE hil_warnings)
