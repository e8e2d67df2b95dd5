# A run on the host: its plan (scenario + command-line overrides), its records
# (log.csv streamed as the run goes, metrics.json), the run directory and the
# design report (design_report.*).
add_library(hil_plant_run STATIC run_log.cpp run_output.cpp design_report.cpp)
target_include_directories(hil_plant_run PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hil_plant_run PUBLIC hil_plant_emulator hil_design hil_config hil_host
                      PRIVATE hil_warnings)

# build/host/bin/hil-to-mcap: a run directory as one MCAP file (docs/mcap.md).
add_executable(hil-to-mcap to_mcap_main.cpp)
target_link_libraries(hil-to-mcap PRIVATE hil_mcap hil_host hil_warnings)
set_target_properties(hil-to-mcap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
