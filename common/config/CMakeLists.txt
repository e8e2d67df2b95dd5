# Host-only scenario loader (toml++ header-only with TOML_EXCEPTIONS 0).
add_library(hil_config STATIC scenario.cpp)
target_link_libraries(hil_config PUBLIC hil_common PRIVATE hil_warnings)
# Errors are values here (a first-error record, no throw): -fno-exceptions
# makes the compiler hold the loader to that.
target_compile_options(hil_config PRIVATE -fno-exceptions)
