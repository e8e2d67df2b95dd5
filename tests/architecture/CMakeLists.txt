# tests/architecture: the dependency rules of docs/architecture.md, read from
# every #include and target_link_libraries of common/, firmware/, hil_plant/;
# and a check that each kind of break is caught (on a copy of the tree).
add_test(NAME architecture_dependencies_point_one_way
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_architecture.py)
set_tests_properties(architecture_dependencies_point_one_way PROPERTIES LABELS unit TIMEOUT 120)
