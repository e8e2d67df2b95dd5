# On-target images, run under QEMU (-M netduinoplus2) by tests/qemu/.

# First light: start-up, FPU, semihosting output and exit status, Eigen
# fixed-size math, SysTick release, instruction counter.
hil_stm32f4_image(hil-mcu-smoke SOURCES smoke_main.cpp)
