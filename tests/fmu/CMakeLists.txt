# FMI 2.0 import and export (hil_plant/fmu, hil_plant/fmu_export): a test FMU
# written in C (a pendulum, with knobs that make it fail on purpose) packed
# into good and bad FMUs at build time; the importer's errors for each bad
# one; hil-fmu run; the exported plant FMU imported back (bit-identical to the
# native plant in hil-sim: round_trip_test.sh).
set(_src ${CMAKE_CURRENT_SOURCE_DIR}/test_fmus)
set(_out ${CMAKE_CURRENT_BINARY_DIR}/fmus)

add_library(test_fmu_pendulum SHARED ${_src}/pendulum.c)
add_library(test_fmu_pendulum_no_do_step SHARED ${_src}/pendulum.c)
target_compile_definitions(test_fmu_pendulum_no_do_step PRIVATE HIL_TEST_OMIT_DO_STEP)
foreach(_t test_fmu_pendulum test_fmu_pendulum_no_do_step)
  target_include_directories(${_t} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${_t} PRIVATE m)
  set_target_properties(${_t} PROPERTIES C_VISIBILITY_PRESET hidden PREFIX "" OUTPUT_NAME pendulum
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lib/${_t})
endforeach()

# _test_fmu(NAME XML LIBRARY_TARGET PLATFORM_DIR): fmus/NAME.fmu holding XML as
# modelDescription.xml and the library under binaries/PLATFORM_DIR/.
set(_fmus)
function(_test_fmu name xml lib platform)
  set(stage ${CMAKE_CURRENT_BINARY_DIR}/stage/${name})
  add_custom_command(
    OUTPUT ${_out}/${name}.fmu
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${stage}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${stage}/binaries/${platform} ${_out}
    COMMAND ${CMAKE_COMMAND} -E copy ${_src}/${xml} ${stage}/modelDescription.xml
    COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:${lib}> ${stage}/binaries/${platform}/
    COMMAND ${CMAKE_COMMAND} -E chdir ${stage} ${CMAKE_COMMAND} -E tar cf ${_out}/${name}.fmu
            --format=zip modelDescription.xml binaries
    DEPENDS ${_src}/${xml} ${lib}
    VERBATIM)
  set(_fmus ${_fmus} ${_out}/${name}.fmu PARENT_SCOPE)
endfunction()
_test_fmu(pendulum pendulum.xml test_fmu_pendulum linux64)
_test_fmu(fmi1 pendulum_fmi1.xml test_fmu_pendulum linux64)
_test_fmu(model_exchange pendulum_model_exchange.xml test_fmu_pendulum linux64)
_test_fmu(truncated_xml pendulum_truncated.xml test_fmu_pendulum linux64)
_test_fmu(windows_only pendulum.xml test_fmu_pendulum win64)
_test_fmu(no_do_step pendulum.xml test_fmu_pendulum_no_do_step linux64)
add_custom_target(test_fmus DEPENDS ${_fmus})

hil_add_gtest(fmu_import_test SOURCES fmu_import_test.cpp LIBS hil_fmu hil_plant_run
              LABELS unit)
add_dependencies(fmu_import_test test_fmus plant_fmu)
target_compile_definitions(fmu_import_test PRIVATE
  HIL_TEST_FMU_DIR="${_out}" HIL_PLANT_FMU="${PROJECT_BINARY_DIR}/fmu/hil_plant.fmu"
  HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

hil_add_gtest(model_description_test SOURCES model_description_test.cpp LIBS hil_fmu LABELS unit)

# The exported plant imported back: hil-sim bit-identical to the native plant
# (Examples 1 and 2, double and fixed), its cost within 1.5x of the native run.
add_test(NAME fmu_round_trip_bit_identical_and_cost
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/round_trip_test.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(fmu_round_trip_bit_identical_and_cost PROPERTIES LABELS unit TIMEOUT 600)

# Over vcan0 (label vcan): hil-plant with an FMU plant in lockstep, log.csv
# bit-identical to hil-sim's with the same FMU — the test pendulum, and the
# exported plant on Examples 1 and 2 (so, by the round trip above, to the
# native plant). The scenarios are written here, with the FMUs' paths.
set(_hil_test ${PROJECT_SOURCE_DIR}/tests/hil/hil_test.py --bin ${PROJECT_BINARY_DIR}/bin
    --root ${PROJECT_SOURCE_DIR})
function(_fmu_scenario out base fmu_lines)
  file(READ ${PROJECT_SOURCE_DIR}/scenarios/paper/${base}.toml _text)
  file(WRITE ${out} "${_text}\n[plant.fmu]\n${fmu_lines}\n")
endfunction()
_fmu_scenario(${CMAKE_CURRENT_BINARY_DIR}/pendulum_plant.toml example2_spsd
  "path = \"${_out}/pendulum.fmu\"\ntorque_input = \"tau_Nm\"")
foreach(_ex example1 example2_spsd)
  _fmu_scenario(${CMAKE_CURRENT_BINARY_DIR}/${_ex}_exported_plant.toml ${_ex}
    "path = \"${PROJECT_BINARY_DIR}/fmu/hil_plant.fmu\"\nplant_parameters = true\n[plant.fmu.parameters]\nactuator = 0")
endforeach()
add_test(NAME hil_lockstep_pendulum_fmu_plant_bit_identical_to_sim
         COMMAND /usr/bin/python3 ${_hil_test} lockstep ${CMAKE_CURRENT_BINARY_DIR}/pendulum_plant.toml 10)
add_test(NAME hil_lockstep_exported_plant_fmu_example2_bit_identical_to_sim
         COMMAND /usr/bin/python3 ${_hil_test} lockstep
                 ${CMAKE_CURRENT_BINARY_DIR}/example2_spsd_exported_plant.toml 10)
add_test(NAME hil_lockstep_exported_plant_fmu_example1_bit_identical_to_sim
         COMMAND /usr/bin/python3 ${_hil_test} lockstep
                 ${CMAKE_CURRENT_BINARY_DIR}/example1_exported_plant.toml 3)
set_tests_properties(hil_lockstep_pendulum_fmu_plant_bit_identical_to_sim
                     hil_lockstep_exported_plant_fmu_example2_bit_identical_to_sim
                     hil_lockstep_exported_plant_fmu_example1_bit_identical_to_sim
                     PROPERTIES LABELS vcan SKIP_RETURN_CODE 77 TIMEOUT 900)
