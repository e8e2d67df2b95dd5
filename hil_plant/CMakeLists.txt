# hil_plant/: the plant emulator (ground truth of what the actuator did),
# hil-sim (firmware task + plant loop in one process) and hil-plant (the
# emulator process on SocketCAN).
add_subdirectory(core)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/can/CMakeLists.txt)
  add_subdirectory(can)
endif()
