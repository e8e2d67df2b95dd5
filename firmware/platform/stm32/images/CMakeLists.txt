# On-target images, run under QEMU by tests/qemu/: -M netduinoplus2 for the
# STM32F405 (mcu preset), -M netduino2 for the STM32F205 (mcu-m3 preset).

# First light: start-up, FPU, semihosting output and exit status, Eigen
# fixed-size math, SysTick release, instruction counter.
hil_stm32_image(hil-mcu-smoke SOURCES smoke_main.cpp)

# Images that must fail to build (no heap), built only by tests/qemu/.
hil_stm32_image(hil-mcu-heap-probe SOURCES heap_probe_main.cpp)
hil_stm32_image(hil-mcu-heap-probe-sbrk SOURCES heap_probe_main.cpp)
target_compile_definitions(hil-mcu-heap-probe-sbrk PRIVATE HIL_HEAP_PROBE_PROVIDES_SBRK)
set_target_properties(hil-mcu-heap-probe hil-mcu-heap-probe-sbrk PROPERTIES EXCLUDE_FROM_ALL ON)

# Software-in-the-loop: the control law closing the loop on the compiled-in
# plant emulator, one image per controller scalar. The scenario is compiled in
# as a header (no file system on the target), written at build time by the
# host program hil-scenario-header (hil_plant/mcu_header/): the host's loader
# validates the scenario, and the header holds what hil-sim makes of it.
set(HIL_SIL_SCENARIO ${PROJECT_SOURCE_DIR}/scenarios/paper/example1.toml CACHE FILEPATH
    "Scenario compiled into the hil-mcu-sil-* and hil-mcu-firmware images")
set(HIL_SCENARIO_HEADER_TOOL ${PROJECT_SOURCE_DIR}/build/host/bin/hil-scenario-header
    CACHE FILEPATH "The host's hil-scenario-header (built by the host preset)")
if(NOT EXISTS ${HIL_SCENARIO_HEADER_TOOL})
  message(WARNING "${HIL_SCENARIO_HEADER_TOOL} not found: build the host preset first "
                  "(cmake --workflow --preset host or tools/test); the images need it")
endif()
set(_sil_header_dir ${CMAKE_CURRENT_BINARY_DIR}/sil_generated)
# A target, not an OUTPUT rule, so that it runs on every build and sees a
# rebuilt tool or an edited scenario; the tool only rewrites the header when
# it changes, and BYPRODUCTS lets Ninja rebuild the images only then.
add_custom_target(hil_sil_scenario_header
  COMMAND ${CMAKE_COMMAND} -DTOOL=${HIL_SCENARIO_HEADER_TOOL} -DSCENARIO=${HIL_SIL_SCENARIO}
          -DOUT=${_sil_header_dir}/sil_scenario.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/scenario_header.cmake
  BYPRODUCTS ${_sil_header_dir}/sil_scenario.hpp
  COMMENT "Scenario header from ${HIL_SIL_SCENARIO}"
  VERBATIM)

foreach(_scalar float fixed)
  hil_stm32_image(hil-mcu-sil-${_scalar} SOURCES sil_main.cpp)
  target_include_directories(hil-mcu-sil-${_scalar} PRIVATE ${_sil_header_dir})
  add_dependencies(hil-mcu-sil-${_scalar} hil_sil_scenario_header)
endforeach()
target_compile_definitions(hil-mcu-sil-fixed PRIVATE HIL_IMAGE_SCALAR_FIXED)  # image_scalar.hpp

# The controller image: the control task on CAN1 (bxCAN), float controller,
# the scenario's controller side compiled in. The size budgets are for this one.
# Not built for the STM32F205 (mcu-m3): its bit timing is for the F405's 42 MHz APB1.
if(HIL_MCU_CHIP STREQUAL "stm32f405")
  hil_stm32_image(hil-mcu-firmware SOURCES firmware_main.cpp LIBS hil_stm32_bxcan)
  target_include_directories(hil-mcu-firmware PRIVATE ${_sil_header_dir})
  add_dependencies(hil-mcu-firmware hil_sil_scenario_header)
endif()

# Processor in the loop: the control task on SLCAN over USART1 (no plant
# inside), one image per controller scalar, the scenario HIL_PIL_SCENARIO's
# controller side compiled in. tools/run-pil bridges the line to hil-plant.
set(HIL_PIL_SCENARIO ${PROJECT_SOURCE_DIR}/scenarios/paper/example2_spsd.toml CACHE FILEPATH
    "Scenario compiled into the hil-mcu-pil-* images")
set(_pil_header_dir ${CMAKE_CURRENT_BINARY_DIR}/pil_generated)
add_custom_target(hil_pil_scenario_header
  COMMAND ${CMAKE_COMMAND} -DTOOL=${HIL_SCENARIO_HEADER_TOOL} -DSCENARIO=${HIL_PIL_SCENARIO}
          -DOUT=${_pil_header_dir}/sil_scenario.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/scenario_header.cmake
  BYPRODUCTS ${_pil_header_dir}/sil_scenario.hpp
  COMMENT "PIL scenario header from ${HIL_PIL_SCENARIO}"
  VERBATIM)
foreach(_scalar float fixed)
  hil_stm32_image(hil-mcu-pil-${_scalar} SOURCES pil_main.cpp LIBS hil_stm32_usart)
  target_include_directories(hil-mcu-pil-${_scalar} PRIVATE ${_pil_header_dir})
  add_dependencies(hil-mcu-pil-${_scalar} hil_pil_scenario_header)
endforeach()
target_compile_definitions(hil-mcu-pil-fixed PRIVATE HIL_IMAGE_SCALAR_FIXED)  # image_scalar.hpp
