# hil_plant/: the plant side of the bench (the ground truth of what the actuator did).
#   emulator/    MCU-safe: the plant emulator (eq. (1) + Δ(t), saturation, link and
#                sensor faults, drive timeout), its lockstep stepper and run metrics;
#                the SIL image links it (hil_plant_emulator, header-only)
#   run/         host: a run's plan (scenario + flags), its records (log.csv,
#                metrics.json) and the run directory
#   process/     hil-plant, the emulator as a process on SocketCAN
#   sim/         hil-sim, the one-process loop (composition point: links firmware/app)
#   sweep/       hil-sweep: sweep specs, the worker pool, shards, Slurm
#   mcu_header/  hil-scenario-header, the MCU images' scenario header (composition point)
add_subdirectory(emulator)
add_subdirectory(run)
add_subdirectory(sim)
add_subdirectory(sweep)
add_subdirectory(mcu_header)
add_subdirectory(process)
add_subdirectory(fmu)
add_subdirectory(fmu_export)
