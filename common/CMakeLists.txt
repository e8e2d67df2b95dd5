# common/: hardware-free, allocation-free math shared by firmware, plant and
# tools. Header-only libraries so the same code compiles for host and MCU with
# the flags of whoever includes it.

add_library(hil_common INTERFACE)
target_include_directories(hil_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hil_common INTERFACE Eigen3::Eigen)
# Eigen must never allocate behind our back: fixed-size types only, and any
# dynamic allocation attempt inside Eigen is a hard error at run time.
target_compile_definitions(hil_common INTERFACE EIGEN_NO_MALLOC EIGEN_MPL2_ONLY)

if(NOT HIL_MCU)
  # Host-only: scenario files (TOML) and the design checker's report. These
  # are the only parts of common/ that use more than Eigen and freestanding
  # C++; nothing on the MCU links them.
  add_subdirectory(config)
endif()
