# tests/error/: the host's one error type (common/error/error.hpp) and the
# scenario loader's errors as that type.
hil_add_gtest(error_test
  SOURCES error_test.cpp
  LABELS unit
  LIBS hil_error hil_config)
