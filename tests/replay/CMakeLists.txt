# tests/replay: hil-replay (firmware/platform/linux/replay) on lockstep records
# made without a bus (lockstep_record.hpp: the task and the lockstep plant over
# the in-memory bus, every frame logged as candump -L).
add_library(hil_replay_record STATIC lockstep_record.cpp)
target_link_libraries(hil_replay_record PUBLIC hil_plant_run hil_firmware_app PRIVATE hil_warnings)

hil_add_gtest(replay_test
  SOURCES replay_test.cpp
  LABELS unit
  LIBS hil_replay hil_replay_record)
target_compile_definitions(replay_test PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The command line: exit codes 0 / 1 / 2, the summary line, file:line of a
# malformed log, a run directory (hil-sim's scenario.json beside the log).
add_executable(make_replay_log make_replay_log.cpp)
target_link_libraries(make_replay_log PRIVATE hil_replay_record hil_warnings)
add_dependencies(hil_unit_tests make_replay_log hil-replay hil-sim)
add_test(NAME replay_cli_exit_codes_and_first_difference
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/replay_cli_test.py
    --bin ${PROJECT_BINARY_DIR}/bin --maker $<TARGET_FILE:make_replay_log>
    --root ${PROJECT_SOURCE_DIR})
set_tests_properties(replay_cli_exit_codes_and_first_difference PROPERTIES LABELS unit)

# --sil: the same batches on the STM32 replay image under QEMU (label qemu: the
# mcu tree's images, HIL_MCU_BUILD_DIR of tests/qemu).
if(NOT HIL_MCU_BUILD_DIR)
  set(HIL_MCU_BUILD_DIR ${PROJECT_SOURCE_DIR}/build/mcu)
endif()
add_test(NAME replay_sil_image_commands_identical_to_host
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/replay_sil_test.py
    --bin ${PROJECT_BINARY_DIR}/bin --maker $<TARGET_FILE:make_replay_log>
    --images ${HIL_MCU_BUILD_DIR}/firmware/platform/stm32/images --root ${PROJECT_SOURCE_DIR})
set_tests_properties(replay_sil_image_commands_identical_to_host PROPERTIES LABELS qemu
                     TIMEOUT 600)
