# Host-only spec readers: the TOML layer (toml_reader, toml_guard; toml++
# header-only with TOML_EXCEPTIONS 0) and the scenario format on it.
add_library(hil_config STATIC toml_guard.cpp toml_reader.cpp toml_writer.cpp scenario.cpp
            reference_csv.cpp)
target_link_libraries(hil_config PUBLIC hil_common hil_error PRIVATE hil_warnings)
# Errors are values here (a first-error record, no throw): -fno-exceptions
# makes the compiler hold the loader to that.
target_compile_options(hil_config PRIVATE -fno-exceptions)
