# tests/stm32/: register-level STM32F405 code against fake
# register blocks (bxCAN, USART, RCC + FLASH clock tree), and the MCU console
# formatter, on the host.
hil_add_gtest(stm32_unit_test
  SOURCES bxcan_test.cpp bxcan_bus_test.cpp text_buffer_test.cpp command_line_test.cpp usart_test.cpp
          clock_tree_test.cpp
  LABELS unit
  LIBS hil_stm32_host)
