cmake_minimum_required(VERSION 3.25)
project(hil_bench VERSION 0.1.0 LANGUAGES C CXX ASM)

# One source tree, two kinds of build:
#  - host (Linux): libraries, hil-sim, hil-firmware, hil-plant, tests, benchmarks
#  - mcu (arm-none-eabi, toolchain/arm-none-eabi.cmake): the STM32F405 images
# MCU flags live in the toolchain file and the MCU targets only; the libraries
# in common/ are built with whatever the toolchain gives them.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(CMAKE_CROSSCOMPILING)
  set(HIL_MCU ON)
else()
  set(HIL_MCU OFF)
endif()

# A build directory first configured while its compiler was missing (e.g.
# `cmake --preset mcu` before tools/setup installed gcc-arm-none-eabi) keeps
# empty per-configuration flags in its cache: every later build would be
# silently unoptimised. Refuse it, naming the directory to delete.
if(CMAKE_BUILD_TYPE)
  string(TOUPPER "${CMAKE_BUILD_TYPE}" _hil_config)
  if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug" AND "${CMAKE_CXX_FLAGS_${_hil_config}}" STREQUAL "")
    message(FATAL_ERROR
      "${CMAKE_BINARY_DIR}: CMAKE_CXX_FLAGS_${_hil_config} is empty in this build's cache "
      "(it was configured before its compiler existed?). Delete ${CMAKE_BINARY_DIR} and "
      "configure again (tools/setup installs the compilers).")
  endif()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Same float bits on the host and the MCU: no contraction of a*b + c into a
# fused multiply-add on either side (GCC contracts by default in C++, and the
# Cortex-M4F's FPv4 has VFMA). With the project's own sin/cos/tanh
# (common/math/portable_float.hpp) a float lockstep PIL run equals hil-sim.
add_compile_options(-ffp-contract=off)

# Warnings as errors for project code (not for third-party headers).
add_library(hil_warnings INTERFACE)
target_compile_options(hil_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Werror -Wshadow -Wdouble-promotion -Wnon-virtual-dtor)

# hil_scenario_header(): the MCU images' scenario header (cmake/).
include(${PROJECT_SOURCE_DIR}/cmake/hil_scenario_header.cmake)

add_subdirectory(common)
add_subdirectory(firmware)
# HIL_FUZZ (the fuzz preset: clang, libFuzzer): the libFuzzer harnesses of
# tests/fuzz instead of the test tree (build only the hil_fuzzers target).
option(HIL_FUZZ "Configure tests/fuzz's libFuzzer harnesses (clang) instead of the tests" OFF)

if(NOT HIL_MCU)
  add_subdirectory(hil_plant)
  if(HIL_FUZZ)
    enable_testing()
    add_subdirectory(tests/fuzz)
  else()
    include(CTest)
    if(BUILD_TESTING)
      add_subdirectory(tests)
    endif()
  endif()
endif()
