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

# The fixed-point code must compile for the Cortex-M4F. On the host the same
# translation unit is an object library (keeps it compiling under the host
# warnings); when arm-none-eabi-g++ is installed a test compiles it for the
# MCU with the firmware's flags.
add_library(fixed_mcu_compile_check OBJECT mcu_compile_check.cpp)
target_link_libraries(fixed_mcu_compile_check PRIVATE hil_common hil_warnings)
find_program(HIL_ARM_GXX arm-none-eabi-g++)
if(HIL_ARM_GXX)
  get_filename_component(_repo_root ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
  add_test(NAME fixed_mcu_compile_check
    COMMAND ${HIL_ARM_GXX} -std=c++17 -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16
      -mfloat-abi=hard -fno-exceptions -fno-rtti -O2 -Wall -Wextra -Wpedantic -Werror
      -Wshadow -Wdouble-promotion -Wno-psabi -DEIGEN_NO_MALLOC -DEIGEN_MPL2_ONLY
      -I${EIGEN3_INCLUDE_DIR} -I${_repo_root}
      -c ${CMAKE_CURRENT_SOURCE_DIR}/mcu_compile_check.cpp
      -o ${CMAKE_CURRENT_BINARY_DIR}/mcu_compile_check.arm.o)
  set_tests_properties(fixed_mcu_compile_check PROPERTIES LABELS unit)
endif()
