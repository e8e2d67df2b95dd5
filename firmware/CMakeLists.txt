# firmware/: the periodic control task (app/) and the platforms it runs on.
add_library(hil_firmware_app INTERFACE)
target_include_directories(hil_firmware_app INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hil_firmware_app INTERFACE hil_common)

if(HIL_MCU)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/platform/stm32f4/CMakeLists.txt)
    add_subdirectory(platform/stm32f4)
  endif()
else()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/platform/linux/CMakeLists.txt)
    add_subdirectory(platform/linux)
  endif()
  # The bxCAN driver and other register-level code are unit-tested on the
  # host against fake register blocks.
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/platform/stm32f4/host/CMakeLists.txt)
    add_subdirectory(platform/stm32f4/host)
  endif()
endif()
