# common/: what the firmware, the plant and the tools share.
#
# MCU-safe part (hil_common, header-only, Eigen and freestanding C++ only, no
# heap, no exceptions): control/ (σ, SP-SD, Z00, PD, the ControlLaw selection),
# model/ (eq. (1), g, Δ(t), references, RK4), protocol/
# (ids, codec, E2E), bus/ (the CanBus interface and the in-memory bus),
# fixed/ and math/. The same headers compile for host and MCU with the flags of
# whoever includes them.
#
# Host-only part (never linked into an MCU image): error/ (the host side's one
# error type), config/ (the TOML scenario loader), design/ (the design checker)
# and host/ (SocketCAN, clock, RT setup, CLI flags, output files, exit codes).
# tests/architecture checks who includes what.

add_library(hil_common INTERFACE)
target_include_directories(hil_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hil_common INTERFACE Eigen3::Eigen)
# Eigen must never allocate behind our back: fixed-size types only, and any
# dynamic allocation attempt inside Eigen is a hard error at run time.
target_compile_definitions(hil_common INTERFACE EIGEN_NO_MALLOC EIGEN_MPL2_ONLY)

if(NOT HIL_MCU)
  add_subdirectory(error)
  add_subdirectory(config)
  add_subdirectory(design)
  add_subdirectory(host)
endif()
