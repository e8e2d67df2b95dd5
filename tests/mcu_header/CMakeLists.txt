# tests/mcu_header/: the MCU images' scenario header. For each scenario,
# hil-scenario-header writes it at build time into this test's binary
# directory (hil_scenario_header(), as for the images), and a test compiled
# against it compares MakeLawConfig and MakePlantConfig with the loader's
# LawConfigFor / PlantConfigFor bit for bit
# (one executable per scenario: every header defines the same names). The
# paper's scenarios, and two more covering the PD law, the minimum-jerk
# reference, linear_tanh, the saturating and linear g, a Z00 initial estimate
# and a fault schedule with max_jump; the trapezoid and chirp stimuli. Plus
# the tool's exit codes (a table reference is refused).
set(_scenarios
  ${PROJECT_SOURCE_DIR}/scenarios/paper/example1.toml
  ${PROJECT_SOURCE_DIR}/scenarios/paper/example2_spsd.toml
  ${PROJECT_SOURCE_DIR}/scenarios/paper/example2_z00.toml
  ${CMAKE_CURRENT_SOURCE_DIR}/data/pd_minimum_jerk.toml
  ${CMAKE_CURRENT_SOURCE_DIR}/data/z00_variant.toml
  ${PROJECT_SOURCE_DIR}/scenarios/stimuli/trapezoid.toml
  ${PROJECT_SOURCE_DIR}/scenarios/stimuli/chirp.toml)
foreach(_scenario ${_scenarios})
  get_filename_component(_name ${_scenario} NAME_WE)
  hil_add_gtest(scenario_header_${_name}_test
    SOURCES generated_header_test.cpp
    LABELS unit
    LIBS hil_plant_run hil_config)
  hil_scenario_header(TARGET scenario_header_${_name} SCENARIO ${_scenario}
                      DIR ${CMAKE_CURRENT_BINARY_DIR}/${_name} FOR scenario_header_${_name}_test)
  target_compile_definitions(scenario_header_${_name}_test PRIVATE
    HIL_SCENARIO_FILE="${_scenario}")
endforeach()

hil_add_gtest(scenario_header_cli_test
  SOURCES cli_test.cpp
  LABELS unit)
target_compile_definitions(scenario_header_cli_test PRIVATE
  HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HIL_SCENARIO_HEADER_PATH="$<TARGET_FILE:hil-scenario-header>")
target_include_directories(scenario_header_cli_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(scenario_header_cli_test hil-scenario-header)
