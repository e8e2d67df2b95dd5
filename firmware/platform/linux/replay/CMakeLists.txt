# firmware/platform/linux/replay: hil-replay, the firmware's control task on a
# recorded bus log (firmware side: no plant code).
#   candump_log.*       candump -L records, read and validated line by line
#   replay.*            the replay bus and the lockstep replay of the task
#   replay_scenario.*   the controller side from a TOML or a run's scenario.json
#   sil_replay.*        --sil: the batches replayed by the STM32 replay image under QEMU
add_library(hil_replay STATIC candump_log.cpp replay.cpp replay_scenario.cpp sil_replay.cpp)
target_link_libraries(hil_replay PUBLIC hil_firmware_app hil_host hil_config PRIVATE hil_warnings)

# build/host/bin/hil-replay
add_executable(hil-replay hil_replay_main.cpp)
target_link_libraries(hil-replay PRIVATE hil_replay hil_warnings)
set_target_properties(hil-replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_compile_definitions(hil-replay PRIVATE HIL_RUN_QEMU="${PROJECT_SOURCE_DIR}/tools/run-qemu")
