# tests/hil_test/: hil-test's pieces in process: the test file reader (overrides,
# actions onto the fault schedule, refusals with file/key/reason), the check
# measurements on a synthetic log.csv, JUnit counts and the encoders.
# bad/: test files hil-test must refuse (tests/claims/claims_test.py bad runs them).
hil_add_gtest(hil_test_runner_test
  SOURCES hil_test_runner_test.cpp
  LABELS unit
  LIBS hil_test_runner)
target_compile_definitions(hil_test_runner_test PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
