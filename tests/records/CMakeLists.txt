# tests/records/: the crash-safe record (common/host/csv_stream.hpp), a full
# disk (a small tmpfs, skipped where it cannot be mounted) and hil-sim on it.
hil_add_gtest(csv_stream_test
  SOURCES csv_stream_test.cpp
  LABELS unit
  LIBS hil_host hil_alloc_counter)
target_compile_definitions(csv_stream_test PRIVATE
  HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HIL_SIM_PATH="$<TARGET_FILE:hil-sim>")
add_dependencies(csv_stream_test hil-sim)
