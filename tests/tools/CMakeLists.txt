# tests/tools: every file directly under tools/ answers --help (exit 0, a usage with its
# options and exit codes, nothing written to the tree) and refuses --no-such-flag (exit 2,
# a usage line on stderr). The commands are found by listing tools/.
add_test(NAME tools_every_command_has_help_and_refuses_unknown_flags
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tool_help_test.py
                 --root ${PROJECT_SOURCE_DIR})
set_tests_properties(tools_every_command_has_help_and_refuses_unknown_flags
                     PROPERTIES LABELS unit TIMEOUT 300)

# tools/results builds docs/results.md from fixture JSON, names each missing input and its
# command, and writes nothing when no input exists (tools/internal/size-report-json too).
add_test(NAME tools_results_page_from_fixture_json_names_missing_inputs
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/results_test.py
                 --root ${PROJECT_SOURCE_DIR})
set_tests_properties(tools_results_page_from_fixture_json_names_missing_inputs
                     PROPERTIES LABELS unit TIMEOUT 60)

# docs/outputs.md names every log.csv/firmware.csv/timing.csv column and every metrics.json,
# scenario.json, firmware.json and bus.json key the code writes (a 1 s hil-sim run + the source).
add_test(NAME tools_outputs_doc_names_every_column_and_key
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/outputs_doc_test.py
                 --root ${PROJECT_SOURCE_DIR} --hil-sim $<TARGET_FILE:hil-sim>)
set_tests_properties(tools_outputs_doc_names_every_column_and_key
                     PROPERTIES LABELS unit TIMEOUT 60)

# docs/README.md lists every page under docs/ once and nothing else.
add_test(NAME tools_docs_index_lists_every_page
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs_index_test.py
                 --root ${PROJECT_SOURCE_DIR})
set_tests_properties(tools_docs_index_lists_every_page PROPERTIES LABELS unit TIMEOUT 30)
