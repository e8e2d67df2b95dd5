# tests/closed_loop/ (slow): the closed loop's acceptance on the paper's scenarios,
# the sampled-data findings, the trajectories against tests/data/reference/,
# and the Lyapunov check of eqs. (10)–(12).

hil_add_gtest(closed_loop_test
  SOURCES acceptance_test.cpp lyapunov_test.cpp latency_compensation_test.cpp
  LABELS slow
  LIBS hil_sim_lib)
target_compile_definitions(closed_loop_test PRIVATE
  HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HIL_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/data/reference"
  HIL_SIM_PATH="$<TARGET_FILE:hil-sim>")
add_dependencies(closed_loop_test hil-sim)
