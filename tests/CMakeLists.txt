# tests/: one folder per area, each with its own CMakeLists.txt. Fast unit
# tests carry the label "unit"; closed-loop runs "slow"; tests that need a
# vcan0 interface "vcan" (tools/test runs those inside User-Mode Linux where
# the host kernel has no CAN); QEMU runs "qemu".
find_package(GTest REQUIRED)
include(GoogleTest)

# hil_add_gtest(NAME SOURCES... [LABELS l...] [LIBS lib...])
function(hil_add_gtest name)
  cmake_parse_arguments(T "" "" "SOURCES;LABELS;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest_main GTest::gmock ${T_LIBS} hil_warnings)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB _areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_area ${_areas})
  if(IS_DIRECTORY ${_area} AND EXISTS ${_area}/CMakeLists.txt)
    add_subdirectory(${_area})
  endif()
endforeach()
