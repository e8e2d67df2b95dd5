# Protocol (common/protocol): CRC, E2E, the message catalogue, the codec, DBC
# agreement, fuzz.
hil_add_gtest(protocol_test
  SOURCES crc8_test.cpp e2e_test.cpp catalogue_test.cpp messages_test.cpp dbc_agreement_test.cpp fuzz_test.cpp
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

# The Python codec (tools/hilbench) against the C++ codec: tools/decode-candump
# on encoder frames plus bad ones (values bit for bit), the Python encoder on
# the C++ encoder's inputs, and tools/fault-frame's frames through the C++ decoder.
add_executable(make_candump_sample make_candump_sample.cpp)
target_link_libraries(make_candump_sample PRIVATE hil_common hil_warnings)
add_dependencies(hil_unit_tests make_candump_sample)
add_test(NAME decode_candump_matches_cpp_decoder
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/decode_candump_test.py
    $<TARGET_FILE:make_candump_sample> ${PROJECT_SOURCE_DIR}/tools/decode-candump
    ${PROJECT_SOURCE_DIR}/common/protocol/hil_bench.dbc
    ${CMAKE_CURRENT_BINARY_DIR}/decode_candump ${PROJECT_SOURCE_DIR}/tools/fault-frame)
set_tests_properties(decode_candump_matches_cpp_decoder PROPERTIES LABELS unit)
add_test(NAME dbc_tool_writes_other_nodes
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dbc_nodes_test.py
    ${PROJECT_SOURCE_DIR}/tools/dbc ${PROJECT_SOURCE_DIR}/common/protocol/hil_bench.dbc)
set_tests_properties(dbc_tool_writes_other_nodes PROPERTIES LABELS unit)
