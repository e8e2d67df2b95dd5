# The plant emulator, MCU-safe and header-only: what hil-sim, hil-plant and the
# MCU's SIL image integrate. Only MCU-safe common/ (tests/architecture).
add_library(hil_plant_emulator INTERFACE)
target_include_directories(hil_plant_emulator INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(hil_plant_emulator INTERFACE hil_common)
