# tools/plot (Python, matplotlib) on synthetic run, sweep and timing directories.
# Debian's interpreter: the python3 on PATH may lack python3-matplotlib / python3-numpy.
# The script exits 77 (skipped) when they are missing.
set(HIL_PLOT_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with matplotlib for tools/plot tests")
if(EXISTS ${HIL_PLOT_PYTHON})
  add_test(NAME plot_tool_writes_figures_and_rejects_bad_input
           COMMAND ${HIL_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_plot.py)
  set_tests_properties(plot_tool_writes_figures_and_rejects_bad_input PROPERTIES
    LABELS unit
    SKIP_RETURN_CODE 77
    TIMEOUT 300
    ENVIRONMENT "HIL_PLOT_TOOL=${PROJECT_SOURCE_DIR}/tools/plot;MPLBACKEND=Agg")
else()
  message(STATUS "tests/plot: ${HIL_PLOT_PYTHON} not found; plot tool test not registered")
endif()
