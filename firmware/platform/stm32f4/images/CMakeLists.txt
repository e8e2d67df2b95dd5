# On-target images, run under QEMU (-M netduinoplus2) by tests/qemu/.

# First light: start-up, FPU, semihosting output and exit status, Eigen
# fixed-size math, SysTick release, instruction counter.
hil_stm32f4_image(hil-mcu-smoke SOURCES smoke_main.cpp)

# Images that must fail to build (no heap), built only by tests/qemu/.
hil_stm32f4_image(hil-mcu-heap-probe SOURCES heap_probe_main.cpp)
hil_stm32f4_image(hil-mcu-heap-probe-sbrk SOURCES heap_probe_main.cpp)
target_compile_definitions(hil-mcu-heap-probe-sbrk PRIVATE HIL_HEAP_PROBE_PROVIDES_SBRK)
set_target_properties(hil-mcu-heap-probe hil-mcu-heap-probe-sbrk PROPERTIES EXCLUDE_FROM_ALL ON)

# Software-in-the-loop: the control law closing the loop on the compiled-in
# plant emulator, one image per controller scalar. The scenario is transcribed
# into a header at build time (no file system on the target).
set(HIL_SIL_SCENARIO ${PROJECT_SOURCE_DIR}/scenarios/paper/example1.toml CACHE FILEPATH
    "Scenario compiled into the hil-mcu-sil-* images")
set(_sil_header_dir ${CMAKE_CURRENT_BINARY_DIR}/sil_generated)
add_custom_command(
  OUTPUT ${_sil_header_dir}/sil_scenario.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_sil_header_dir}
  COMMAND ${PROJECT_SOURCE_DIR}/tools/scenario-header ${HIL_SIL_SCENARIO} ${_sil_header_dir}/sil_scenario.hpp
  DEPENDS ${HIL_SIL_SCENARIO} ${PROJECT_SOURCE_DIR}/tools/scenario-header
  COMMENT "Scenario header from ${HIL_SIL_SCENARIO}"
  VERBATIM)
add_custom_target(hil_sil_scenario_header DEPENDS ${_sil_header_dir}/sil_scenario.hpp)

foreach(_scalar float fixed)
  hil_stm32f4_image(hil-mcu-sil-${_scalar} SOURCES sil_main.cpp)
  target_include_directories(hil-mcu-sil-${_scalar} PRIVATE ${_sil_header_dir})
  add_dependencies(hil-mcu-sil-${_scalar} hil_sil_scenario_header)
endforeach()
target_compile_definitions(hil-mcu-sil-fixed PRIVATE HIL_SIL_SCALAR_FIXED)

# The controller image: the control task on CAN1 (bxCAN), float controller,
# the scenario's controller side compiled in. The size budgets are for this one.
hil_stm32f4_image(hil-mcu-firmware SOURCES firmware_main.cpp LIBS hil_stm32f4_bxcan)
target_include_directories(hil-mcu-firmware PRIVATE ${_sil_header_dir})
add_dependencies(hil-mcu-firmware hil_sil_scenario_header)
