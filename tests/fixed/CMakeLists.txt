# tests/fixed/: the Q-format type, its Eigen integration, tanh/sin/cos error
# bounds, and the SP-SD controller closed loop in fixed point.
hil_add_gtest(fixed_unit_test
  SOURCES q_format_test.cpp eigen_test.cpp fixed_math_test.cpp
  LABELS unit
  LIBS hil_common)

# The same unit tests under UBSan: saturation paths must be free of undefined
# behaviour (signed overflow, shifts of negative values, out-of-range casts).
hil_add_gtest(fixed_ubsan_test
  SOURCES q_format_test.cpp eigen_test.cpp fixed_math_test.cpp
  LABELS unit
  LIBS hil_common)
target_compile_options(fixed_ubsan_test PRIVATE
  -fsanitize=undefined -fsanitize=float-cast-overflow -fno-sanitize-recover=all)
target_link_options(fixed_ubsan_test PRIVATE -fsanitize=undefined)

hil_add_gtest(fixed_closed_loop_test
  SOURCES closed_loop_test.cpp
  LABELS slow
  LIBS hil_common)
