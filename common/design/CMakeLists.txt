# Host-only design analysis of a scenario (Assumptions 1-4, the ε bound (7),
# the input bound, sampling and latency edges): hil-sim --check, the run's
# design report, the sweep. Never in an MCU image.
add_library(hil_design STATIC design_check.cpp)
target_link_libraries(hil_design PUBLIC hil_common PRIVATE hil_warnings)
