# hil_plant/fmu_export/: the bench's plant as an FMI 2.0 co-simulation FMU,
# build/host/fmu/hil_plant.fmu: binaries/linux64/hil_plant.so (eq. (1) + the
# actuator of eq. (3), the emulator's own integrator) and modelDescription.xml
# (written by plant_fmu_describe from the same variable table). Its start
# values are a scenario's [plant] (HIL_FMU_SCENARIO, default Example 2),
# compiled in through hil_scenario_header() as for the MCU images.
set(HIL_FMU_SCENARIO ${PROJECT_SOURCE_DIR}/scenarios/paper/example2_spsd.toml CACHE FILEPATH
    "Scenario whose [plant] gives the exported plant FMU's start values")
set(_fmu_dir ${PROJECT_BINARY_DIR}/fmu)
set(_stage ${CMAKE_CURRENT_BINARY_DIR}/stage)
file(SHA256 ${HIL_FMU_SCENARIO} _scenario_hash)
file(SHA256 ${CMAKE_CURRENT_SOURCE_DIR}/plant_fmu_model.hpp _model_hash)
string(SHA256 _guid "${_scenario_hash}${_model_hash}")
string(SUBSTRING ${_guid} 0 32 _guid)

add_library(hil_plant_fmu SHARED plant_fmu.cpp)
add_executable(plant_fmu_describe plant_fmu_describe.cpp)
foreach(_t hil_plant_fmu plant_fmu_describe)
  target_link_libraries(${_t} PRIVATE hil_plant_emulator hil_warnings)
  target_compile_definitions(${_t} PRIVATE HIL_FMU_GUID="{${_guid}}")
endforeach()
hil_scenario_header(TARGET plant_fmu_scenario SCENARIO ${HIL_FMU_SCENARIO}
                    DIR ${CMAKE_CURRENT_BINARY_DIR}/scenario FOR hil_plant_fmu plant_fmu_describe)
set_target_properties(hil_plant_fmu PROPERTIES
  OUTPUT_NAME hil_plant PREFIX "" CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${_stage}/binaries/linux64)

add_custom_command(
  OUTPUT ${_fmu_dir}/hil_plant.fmu
  COMMAND plant_fmu_describe ${_stage}/modelDescription.xml
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_fmu_dir}
  COMMAND ${CMAKE_COMMAND} -E chdir ${_stage} ${CMAKE_COMMAND} -E tar cf
          ${_fmu_dir}/hil_plant.fmu --format=zip modelDescription.xml binaries
  DEPENDS hil_plant_fmu plant_fmu_describe
  COMMENT "Packing the plant FMU build/host/fmu/hil_plant.fmu"
  VERBATIM)
add_custom_target(plant_fmu ALL DEPENDS ${_fmu_dir}/hil_plant.fmu)
