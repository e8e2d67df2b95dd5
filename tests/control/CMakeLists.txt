# tests/control/: saturation functions, regressor, SP-SD / Z00 / PD steps,
# and (own binary, global new/malloc replaced) the no-allocation check.
hil_add_gtest(control_unit_test
  SOURCES saturation_test.cpp controllers_test.cpp latency_predictor_test.cpp
          portable_float_test.cpp reference_sampler_test.cpp tanh_from_expm1_test.cpp
  LABELS unit
  LIBS hil_common)

hil_add_gtest(control_allocation_test
  SOURCES allocation_test.cpp
  LABELS unit
  LIBS hil_common)
