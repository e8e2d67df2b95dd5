# Register-level STM32F405 code built for the host, for unit tests against
# fake register blocks (tests/stm32/). No MCU flags, no start-up code.
add_library(hil_stm32_host STATIC ../bxcan.cpp ../bxcan_bus.cpp ../usart.cpp ../clock_tree.cpp)
target_link_libraries(hil_stm32_host PUBLIC hil_firmware_app PRIVATE hil_warnings)
