# tests/: one folder per area, each with its own CMakeLists.txt. Fast unit
# tests carry the label "unit"; closed-loop runs "slow"; tests that need a
# vcan0 interface "vcan" (tools/test runs those inside User-Mode Linux where
# the host kernel has no CAN); QEMU runs "qemu".
find_package(GTest REQUIRED)
include(GoogleTest)

# hil_unit_tests: every executable a "unit"-labelled test runs, and only those
# (the asan preset builds this target: no benchmarks, no slow or vcan tests).
# Tests that run a program (hil-sim, hil-plant, ...) add_dependencies on it,
# so it comes along.
add_custom_target(hil_unit_tests)

# hil_add_gtest(NAME SOURCES... [LABELS l...] [LIBS lib...])
function(hil_add_gtest name)
  cmake_parse_arguments(T "" "" "SOURCES;LABELS;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest_main GTest::gmock ${T_LIBS} hil_warnings)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
  if("unit" IN_LIST T_LABELS)
    add_dependencies(hil_unit_tests ${name})
  endif()
endfunction()

file(GLOB _areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_area ${_areas})
  if(IS_DIRECTORY ${_area} AND EXISTS ${_area}/CMakeLists.txt)
    add_subdirectory(${_area})
  endif()
endforeach()
