# Protocol (common/protocol): CRC, E2E, codec, DBC agreement, fuzz.
hil_add_gtest(protocol_test
  SOURCES crc8_test.cpp e2e_test.cpp messages_test.cpp dbc_agreement_test.cpp fuzz_test.cpp
  LABELS unit
  LIBS hil_common)
target_compile_definitions(protocol_test PRIVATE
  HIL_DBC_PATH="${PROJECT_SOURCE_DIR}/common/protocol/hil_bench.dbc")

# The same headers must compile for the MCU (where arm-none-eabi-g++ exists).
find_program(HIL_ARM_GXX arm-none-eabi-g++)
if(HIL_ARM_GXX)
  add_test(NAME protocol_compiles_for_cortex_m4
    COMMAND ${HIL_ARM_GXX} -std=c++17 -fno-exceptions -fno-rtti -mcpu=cortex-m4 -mthumb
      -mfloat-abi=hard -mfpu=fpv4-sp-d16 -Os -Wall -Wextra -Wpedantic -Werror -Wshadow
      -Wdouble-promotion -Wconversion -I${PROJECT_SOURCE_DIR}
      -c ${CMAKE_CURRENT_SOURCE_DIR}/mcu_compile_probe.cpp -o mcu_compile_probe.o
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(protocol_compiles_for_cortex_m4 PROPERTIES LABELS unit)
endif()
