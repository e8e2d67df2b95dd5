# firmware/: the periodic control task (app/) and the platforms it runs on.
# app/ uses common/'s MCU-safe part only; platform/linux adds common/host/,
# platform/stm32 the registers. Neither includes hil_plant/ (the MCU's SIL
# images are the one named exception: they link the plant model).
add_library(hil_firmware_app INTERFACE)
target_include_directories(hil_firmware_app INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hil_firmware_app INTERFACE hil_common)

if(HIL_MCU)
  add_subdirectory(platform/stm32)
else()
  add_subdirectory(platform/linux)
  # The bxCAN driver and other register-level code are unit-tested on the
  # host against fake register blocks.
  add_subdirectory(platform/stm32/host)
endif()
