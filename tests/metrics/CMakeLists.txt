# tests/metrics/: a figure over an empty window is absent (null + reason in
# metrics.json, "n/a" in text), never 0 — RunMetrics, its JSON and text, and
# hil-sim's output for a run shorter than the settling time.
hil_add_gtest(run_metrics_test
  SOURCES run_metrics_test.cpp
  LABELS unit
  LIBS hil_plant_run)
target_compile_definitions(run_metrics_test PRIVATE
  HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HIL_SIM_PATH="$<TARGET_FILE:hil-sim>")
add_dependencies(run_metrics_test hil-sim)
