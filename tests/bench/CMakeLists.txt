# tests/bench/: controller_bench (Google Benchmark), not a unit test. One CTest
# smoke run (label "bench") keeps it building and running:
#   build/host/tests/bench/controller_bench
find_package(benchmark REQUIRED)
add_executable(controller_bench controller_bench.cpp)
target_link_libraries(controller_bench PRIVATE benchmark::benchmark hil_sim_lib hil_warnings)
target_compile_definitions(controller_bench PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME controller_bench_smoke COMMAND controller_bench --benchmark_min_time=0.01)
set_tests_properties(controller_bench_smoke PROPERTIES LABELS bench TIMEOUT 120)
