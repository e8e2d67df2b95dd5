# Host-only scenario loader (toml++ header-only, exceptions off in toml++).
add_library(hil_config STATIC scenario.cpp)
target_link_libraries(hil_config PUBLIC hil_common PRIVATE hil_warnings)
