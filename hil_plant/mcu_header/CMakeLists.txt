# build/host/bin/hil-scenario-header: the MCU images' scenario header, written
# from the loader's validated scenario. Also a composition point: the
# controller side through config::LawConfigFor, the plant side through
# plant::PlantConfigFor. The MCU tree runs the one of HIL_HOST_BUILD_DIR
# (hil_scenario_header(), cmake/hil_scenario_header.cmake).
add_executable(hil-scenario-header scenario_header_main.cpp)
target_link_libraries(hil-scenario-header PRIVATE hil_plant_run hil_config hil_host hil_warnings)
set_target_properties(hil-scenario-header PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
