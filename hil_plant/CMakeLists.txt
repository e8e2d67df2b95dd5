# hil_plant/: the plant emulator (ground truth of what the actuator did):
#   core/  the emulator, its lockstep stepper, run records (plant side only)
#   can/   hil-plant, the emulator process on SocketCAN
#   sim/   hil-sim, the one-process loop (composition point: links firmware/app)
add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(can)
