# hil_scenario_header(TARGET name SCENARIO file.toml DIR dir [FOR target...])
#
# DIR/sil_scenario.hpp, the scenario compiled into an MCU image (no file
# system on the target), written at build time by the host program
# hil-scenario-header (hil_plant/mcu_header/): the host's loader validates the
# scenario (a bad one stops the build with the loader's message) and the
# header holds what hil-sim makes of it. TARGET is a custom target that runs
# on every build, so it sees an edited scenario or a rebuilt tool; the tool
# rewrites the header only when it changes, and BYPRODUCTS lets Ninja rebuild
# what includes it only then. Each FOR target gets DIR on its include path
# and a dependency on TARGET.
#
# The tool: the hil-scenario-header target of this tree (host builds), or in
# a cross-compiled tree, where no host program can be built, the one of the
# host build tree HIL_HOST_BUILD_DIR (imported; configuring stops with the
# command to run when it is not there).
include_guard(GLOBAL)
set(_hil_write_scenario_header ${CMAKE_CURRENT_LIST_DIR}/write_scenario_header.cmake)

if(CMAKE_CROSSCOMPILING)
  set(HIL_HOST_BUILD_DIR ${PROJECT_SOURCE_DIR}/build/host CACHE PATH
      "Host build tree whose bin/hil-scenario-header writes the MCU images' scenario headers")
endif()

function(_hil_import_scenario_header_tool)
  set(tool ${HIL_HOST_BUILD_DIR}/bin/hil-scenario-header)
  if(NOT EXISTS ${tool})
    message(FATAL_ERROR
      "${tool} not found: the MCU images' scenario headers are written by the host program "
      "hil-scenario-header. Build it first (cmake --preset host && cmake --build --preset "
      "host --target hil-scenario-header, or tools/test), or point HIL_HOST_BUILD_DIR at a "
      "host build tree that has it (-DHIL_HOST_BUILD_DIR=...).")
  endif()
  add_executable(hil-scenario-header IMPORTED GLOBAL)
  set_target_properties(hil-scenario-header PROPERTIES IMPORTED_LOCATION ${tool})
endfunction()

function(hil_scenario_header)
  cmake_parse_arguments(H "" "TARGET;SCENARIO;DIR" "FOR" ${ARGN})
  foreach(_arg TARGET SCENARIO DIR)
    if(NOT H_${_arg})
      message(FATAL_ERROR "hil_scenario_header: ${_arg} not given")
    endif()
  endforeach()
  if(NOT TARGET hil-scenario-header)
    _hil_import_scenario_header_tool()
  endif()
  get_filename_component(_name ${H_SCENARIO} NAME)
  add_custom_target(${H_TARGET}
    COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:hil-scenario-header>
            -DSCENARIO=${H_SCENARIO} -DOUT=${H_DIR}/sil_scenario.hpp
            -P ${_hil_write_scenario_header}
    BYPRODUCTS ${H_DIR}/sil_scenario.hpp
    COMMENT "Scenario header from ${_name}"
    VERBATIM)
  get_target_property(_imported hil-scenario-header IMPORTED)
  if(NOT _imported)
    add_dependencies(${H_TARGET} hil-scenario-header)
  endif()
  foreach(_target ${H_FOR})
    target_include_directories(${_target} PRIVATE ${H_DIR})
    add_dependencies(${_target} ${H_TARGET})
  endforeach()
endfunction()
