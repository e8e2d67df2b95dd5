# arm-none-eabi toolchain for the STM32F205 (Cortex-M3, no FPU): float is
# soft-float (libgcc's __aeabi_f*), the rest as for the M4F. The mcu-m3 preset
# uses it with HIL_MCU_CHIP=stm32f205 (linker script, clocks, images).
set(HIL_ARM_CPU_FLAGS "-mcpu=cortex-m3 -mthumb -mfloat-abi=soft")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)
