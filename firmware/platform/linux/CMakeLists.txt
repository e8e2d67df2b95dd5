# firmware/platform/linux: the hil-firmware process (the control task on
# SocketCAN, lockstep or real time). Host plumbing comes from common/host.
#   firmware_options.hpp   its settings and what a loop reports
#   firmware_process.*     the stages of a run (open, wait for start, loop, stop)
#   firmware_loops.*       the three run loops (lockstep, timer, event-triggered)
#   firmware_records.*     firmware.json and timing.csv
# SIGINT/SIGTERM: common/host/stop_signal (shared with hil-plant).
# The templates are instantiated for double, float and ControlFixed here, once.
add_library(hil_firmware_linux STATIC firmware_process.cpp firmware_loops.cpp
            firmware_records.cpp)
target_link_libraries(hil_firmware_linux PUBLIC hil_firmware_app hil_host hil_config
                      hil_alloc_counter PRIVATE hil_warnings)

# build/host/bin/hil-firmware
add_executable(hil-firmware hil_firmware_main.cpp)
target_link_libraries(hil-firmware PRIVATE hil_firmware_linux hil_warnings)
set_target_properties(hil-firmware PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# hil-replay (replay/): the control task on a recorded bus log.
add_subdirectory(replay)
