# hil_plant/: the plant emulator (ground truth of what the actuator did),
# hil-sim (firmware control law + plant loop in one process) and hil-plant
# (the emulator process on SocketCAN).
add_subdirectory(core)
add_subdirectory(sim)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/can/CMakeLists.txt)
  add_subdirectory(can)
endif()
