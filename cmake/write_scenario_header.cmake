# The build step of hil_scenario_header() (cmake -P): writes OUT with the host
# program TOOL (hil-scenario-header) from SCENARIO. The tool validates the
# scenario (exit 2 and the loader's message on a bad one) and leaves the
# header untouched when it would not change, so nothing is rebuilt for nothing.
#
#   cmake -DTOOL=... -DSCENARIO=... -DOUT=... -P write_scenario_header.cmake
foreach(_var TOOL SCENARIO OUT)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "write_scenario_header.cmake: ${_var} not set")
  endif()
endforeach()
if(NOT EXISTS "${TOOL}")
  message(FATAL_ERROR
    "${TOOL} not found: the MCU images' scenario header is written by the host program "
    "hil-scenario-header; build the host preset first (cmake --workflow --preset host or "
    "tools/test), or point HIL_HOST_BUILD_DIR at a host build tree that has it.")
endif()
get_filename_component(_dir "${OUT}" DIRECTORY)
file(MAKE_DIRECTORY "${_dir}")
execute_process(COMMAND "${TOOL}" "${SCENARIO}" "${OUT}" RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "hil-scenario-header failed (${_rc}) on ${SCENARIO}")
endif()
