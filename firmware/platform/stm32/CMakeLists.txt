# STM32 platform (STM32F405 Cortex-M4F, STM32F205 Cortex-M3): run-time, drivers, images.
# Built only in the mcu preset; CPU flags come from toolchain/arm-none-eabi.cmake,
# image-only link options (linker script, map, -nostartfiles) from
# hil_stm32_image() below, never from the libraries.

# The chip: stm32f405 (Cortex-M4F, QEMU netduinoplus2; the mcu preset) or
# stm32f205 (Cortex-M3 without FPU, QEMU netduino2; the mcu-m3 preset, with
# toolchain/arm-none-eabi-cortex-m3.cmake). Same peripherals at the same
# addresses for what the images use (USART1, TIM2, SysTick, RCC enables);
# the F205 has no FPU and no CCM and runs at 120 MHz (board.hpp).
set(HIL_MCU_CHIP stm32f405 CACHE STRING "STM32 the images are linked for: stm32f405 | stm32f205")
set_property(CACHE HIL_MCU_CHIP PROPERTY STRINGS stm32f405 stm32f205)
if(HIL_MCU_CHIP STREQUAL "stm32f205")
  add_compile_definitions(HIL_STM32F205)
elseif(NOT HIL_MCU_CHIP STREQUAL "stm32f405")
  message(FATAL_ERROR "HIL_MCU_CHIP=${HIL_MCU_CHIP}: expected stm32f405 or stm32f205")
endif()
set(HIL_STM32_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(HIL_STM32_LINKER_SCRIPT ${HIL_STM32_DIR}/${HIL_MCU_CHIP}.ld)

# Start-up, vector table, exit/fault path, semihosting, SysTick. An OBJECT
# library so the vector table (referenced by nobody) is always linked.
add_library(hil_stm32_runtime OBJECT
  startup.S
  runtime.cpp
  vector_table.cpp
  semihosting.cpp
  stack_usage.cpp
  systick.cpp
  instruction_counter.cpp)
target_link_libraries(hil_stm32_runtime PUBLIC hil_firmware_app PRIVATE hil_warnings)

# Board bring-up (clock tree, clock enables, pin functions for CAN1 and
# USART1), used by both drivers below.
add_library(hil_stm32_board STATIC board.cpp clock_tree.cpp)
target_link_libraries(hil_stm32_board PUBLIC hil_firmware_app PRIVATE hil_warnings)

# bxCAN driver and the control task's CanBus on it.
add_library(hil_stm32_bxcan STATIC bxcan.cpp bxcan_bus.cpp)
target_link_libraries(hil_stm32_bxcan PUBLIC hil_firmware_app hil_stm32_board PRIVATE hil_warnings)

# USART driver (the SLCAN transport's serial line).
add_library(hil_stm32_usart STATIC usart.cpp usart_wait.cpp)
target_link_libraries(hil_stm32_usart PUBLIC hil_firmware_app hil_stm32_board PRIVATE hil_warnings)

# hil_stm32_image(NAME SOURCES... [LIBS...] [STACK_SIZE bytes])
# An .elf image with the platform's linker script, a map file and the no-heap
# check (tools/internal/check-no-heap) run after every link, and beside it
# NAME.bin (raw flash contents from 0x08000000) and NAME.hex (Intel HEX) for
# flashing tools (tools/flash).
function(hil_stm32_image name)
  cmake_parse_arguments(I "" "STACK_SIZE" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${I_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX .elf
    LINK_DEPENDS "${HIL_STM32_LINKER_SCRIPT};${HIL_STM32_DIR}/stm32_sections.ld")
  target_link_libraries(${name} PRIVATE hil_stm32_runtime ${I_LIBS} hil_warnings)
  target_link_options(${name} PRIVATE
    -nostartfiles
    -T${HIL_STM32_LINKER_SCRIPT}
    -L${HIL_STM32_DIR}  # INCLUDE stm32_sections.ld
    -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map
    -Wl,--no-warn-rwx-segments)
  if(I_STACK_SIZE)
    target_link_options(${name} PRIVATE -Wl,--defsym=HIL_STACK_SIZE=${I_STACK_SIZE})
  endif()
  set(_stem $<TARGET_FILE_DIR:${name}>/${name})
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${PROJECT_SOURCE_DIR}/tools/internal/check-no-heap $<TARGET_FILE:${name}>
    COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${name}> ${_stem}.bin
    COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:${name}> ${_stem}.hex
    BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/${name}.bin ${CMAKE_CURRENT_BINARY_DIR}/${name}.hex
    VERBATIM)
endfunction()

add_subdirectory(images)
