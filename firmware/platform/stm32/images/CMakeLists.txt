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
# as a header written by hil-scenario-header (hil_scenario_header(), cmake/).
set(HIL_SIL_SCENARIO ${PROJECT_SOURCE_DIR}/scenarios/paper/example1.toml CACHE FILEPATH
    "Scenario compiled into the hil-mcu-sil-* and hil-mcu-firmware images")
set(_sil_images hil-mcu-sil-float hil-mcu-sil-fixed)
foreach(_scalar float fixed)
  hil_stm32_image(hil-mcu-sil-${_scalar} SOURCES sil_main.cpp)
endforeach()
target_compile_definitions(hil-mcu-sil-fixed PRIVATE HIL_IMAGE_SCALAR_FIXED)  # image_scalar.hpp

# The controller image: the control task on CAN1 (bxCAN), float controller,
# the scenario's controller side (law, node id, control rate) compiled in.
# The size budgets are for this one. Both chips: the clock tree and the bxCAN
# bit timing follow the chip's plan (clock_tree.hpp).
hil_stm32_image(hil-mcu-firmware SOURCES firmware_main.cpp LIBS hil_stm32_bxcan)
list(APPEND _sil_images hil-mcu-firmware)
hil_scenario_header(TARGET hil_sil_scenario_header SCENARIO ${HIL_SIL_SCENARIO}
                    DIR ${CMAKE_CURRENT_BINARY_DIR}/sil_generated FOR ${_sil_images})

# Processor in the loop: the control task on SLCAN over USART1 (no plant
# inside), one image per controller scalar, the scenario HIL_PIL_SCENARIO's
# controller side compiled in. tools/run-pil bridges the line to hil-plant.
set(HIL_PIL_SCENARIO ${PROJECT_SOURCE_DIR}/scenarios/paper/example2_spsd.toml CACHE FILEPATH
    "Scenario compiled into the hil-mcu-pil-* images")
foreach(_scalar float fixed)
  hil_stm32_image(hil-mcu-pil-${_scalar} SOURCES pil_main.cpp LIBS hil_stm32_usart)
endforeach()
target_compile_definitions(hil-mcu-pil-fixed PRIVATE HIL_IMAGE_SCALAR_FIXED)  # image_scalar.hpp
# Replay (hil-replay --sil): the control task on a recorded bus log's lockstep
# batches read over semihosting, the same controller side as the PIL images.
foreach(_scalar float fixed)
  hil_stm32_image(hil-mcu-replay-${_scalar} SOURCES replay_main.cpp)
endforeach()
target_compile_definitions(hil-mcu-replay-fixed PRIVATE HIL_IMAGE_SCALAR_FIXED)  # image_scalar.hpp
hil_scenario_header(TARGET hil_pil_scenario_header SCENARIO ${HIL_PIL_SCENARIO}
                    DIR ${CMAKE_CURRENT_BINARY_DIR}/pil_generated
                    FOR hil-mcu-pil-float hil-mcu-pil-fixed hil-mcu-replay-float
                        hil-mcu-replay-fixed)
