# tests/config/: scenario loader values and errors, and hil-sim's exit code
# and no-output behaviour on a bad file.
hil_add_gtest(config_unit_test
  SOURCES scenario_test.cpp
  LABELS unit
  LIBS hil_config)
target_compile_definitions(config_unit_test PRIVATE
  HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HIL_SIM_PATH="$<TARGET_FILE:hil-sim>")
add_dependencies(config_unit_test hil-sim)

# Bad scenario fields and command-line overrides of the three programs: rc 2,
# file + key + reason, nothing written, within a second (table-driven).
hil_add_gtest(bad_input_test
  SOURCES bad_input_test.cpp
  LABELS unit
  LIBS hil_config)
target_compile_definitions(bad_input_test PRIVATE
  HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HIL_SIM_PATH="$<TARGET_FILE:hil-sim>"
  HIL_PLANT_PATH="$<TARGET_FILE:hil-plant>"
  HIL_FIRMWARE_PATH="$<TARGET_FILE:hil-firmware>")
add_dependencies(bad_input_test hil-sim hil-plant hil-firmware)

# The field lists drive the reader, Cast, JSON, the MCU header and the key
# reference; every scenario key is listed; docs/scenario_keys.md is generated.
hil_add_gtest(field_list_test
  SOURCES field_list_test.cpp
  LABELS unit
  LIBS hil_plant_run hil_config hil_host)
target_include_directories(field_list_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(field_list_test PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The TOML layer itself: getters' file/key/reason errors, unknown keys, the
# character guard's refused and kept characters.
hil_add_gtest(toml_reader_test
  SOURCES toml_reader_test.cpp
  LABELS unit
  LIBS hil_config)
target_compile_definitions(toml_reader_test PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The stimulus keys: [reference] step, ramp, trapezoid, chirp and table (the
# CSV validated at load, errors naming its line) and the [fault.sensor]
# bias/drift, noise and dropout keys; each good value loaded, each bad one named.
hil_add_gtest(stimulus_config_test
  SOURCES stimulus_config_test.cpp
  LABELS unit
  LIBS hil_config)
target_include_directories(stimulus_config_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(stimulus_config_test PRIVATE
  HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HIL_SIM_PATH="$<TARGET_FILE:hil-sim>")
add_dependencies(stimulus_config_test hil-sim)
