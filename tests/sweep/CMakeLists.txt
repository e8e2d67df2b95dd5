# tests/sweep/: hil-sweep. unit: spec parsing and expansion, the
# pool, shards and merge, the program's exit codes; bench: the 2-worker
# speed-up; slurm: a sweep through a one-node Slurm started by the test.

hil_add_gtest(sweep_spec_test
  SOURCES sweep_spec_test.cpp sweep_pool_test.cpp
  LABELS unit
  LIBS hil_sweep_lib)
target_compile_definitions(sweep_spec_test PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# hil-sweep's exit codes on bad specs and flags (2, with file, key, reason).
add_test(NAME sweep_cli_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cli_test.sh $<TARGET_FILE:hil-sweep>
          ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep_cli_test PROPERTIES LABELS unit TIMEOUT 60)
add_dependencies(hil_unit_tests hil-sweep)

# The in-process pool's speed-up (prints wall times, the 2-worker speed-up,
# the load average; the tables of 1 and 2 workers must be identical).
add_test(NAME sweep_bench
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_bench.sh $<TARGET_FILE:hil-sweep>
          ${CMAKE_CURRENT_SOURCE_DIR}/bench_sweep.toml)
set_tests_properties(sweep_bench PROPERTIES LABELS bench TIMEOUT 300 RUN_SERIAL TRUE)

# One-node Slurm (munged + slurmctld + slurmd started by the test): the merged
# table of an array job equals the in-process one; lost and cancelled tasks
# are named. Skips (77) only where Slurm cannot run (not root, no packages).
add_test(NAME sweep_slurm_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep_test.sh $<TARGET_FILE:hil-sweep>
          ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep.toml)
set_tests_properties(sweep_slurm_test PROPERTIES LABELS slurm TIMEOUT 600 RUN_SERIAL TRUE
  SKIP_RETURN_CODE 77)

# The robustness maps (tools/plot --maps) reproduce the known points from real
# hil-sweep runs: the sampled-data edge near 0.7 ms, SP-SD certified and Z00
# saturating at the paper's point; bad input gets exit 2.
add_test(NAME sweep_maps_reproduce_known_points
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/maps_test.py $<TARGET_FILE:hil-sweep>
          ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep_maps_reproduce_known_points PROPERTIES LABELS unit TIMEOUT 300)
