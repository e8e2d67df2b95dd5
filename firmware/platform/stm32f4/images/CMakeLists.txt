# On-target images, run under QEMU (-M netduinoplus2) by tests/qemu/.

# First light: start-up, FPU, semihosting output and exit status, Eigen
# fixed-size math, SysTick release, instruction counter.
hil_stm32f4_image(hil-mcu-smoke SOURCES smoke_main.cpp)

# Images that must fail to build (no heap), built only by tests/qemu/.
hil_stm32f4_image(hil-mcu-heap-probe SOURCES heap_probe_main.cpp)
hil_stm32f4_image(hil-mcu-heap-probe-sbrk SOURCES heap_probe_main.cpp)
target_compile_definitions(hil-mcu-heap-probe-sbrk PRIVATE HIL_HEAP_PROBE_PROVIDES_SBRK)
set_target_properties(hil-mcu-heap-probe hil-mcu-heap-probe-sbrk PROPERTIES EXCLUDE_FROM_ALL ON)
