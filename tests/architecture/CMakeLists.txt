# tests/architecture: the dependency rules of docs/architecture.md, read from
# every #include and target_link_libraries of common/, firmware/, hil_plant/;
# and a check that each kind of break is caught (on a copy of the tree).
add_test(NAME architecture_dependencies_point_one_way
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_architecture.py)
set_tests_properties(architecture_dependencies_point_one_way PROPERTIES LABELS unit TIMEOUT 120)

# Every non-test function at most 80 lines (C++ in common/, firmware/,
# hil_plant/; Python in tools/ and tests/' support code), the five longest
# printed; and the checker reporting long functions injected into a copy.
add_test(NAME architecture_functions_at_most_80_lines
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_function_length.py)
add_test(NAME architecture_function_length_check_reports_long_functions
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_function_length.py)
set_tests_properties(architecture_functions_at_most_80_lines
                     architecture_function_length_check_reports_long_functions
                     PROPERTIES LABELS unit TIMEOUT 120)
