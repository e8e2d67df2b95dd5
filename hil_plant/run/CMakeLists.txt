# A run on the host: its plan (scenario + command-line overrides), its records
# (log.csv streamed as the run goes, metrics.json), the run directory and the
# design report (design_report.*).
add_library(hil_plant_run STATIC run_log.cpp run_output.cpp design_report.cpp)
target_include_directories(hil_plant_run PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hil_plant_run PUBLIC hil_plant_emulator hil_design hil_config hil_host
                      PRIVATE hil_warnings)
