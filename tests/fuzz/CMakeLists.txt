# tests/fuzz: libFuzzer harnesses: the frame decoders + E2E +
# ControlTask/LockstepPlant (frame_fuzzer), the scenario loader
# (scenario_fuzzer) and the sweep-spec loader with its expansion
# (sweep_fuzzer) and the FMU importer's modelDescription.xml reader
# (model_description_fuzzer), each with its committed seed corpus in corpus/NAME/.
#
#  - The fuzz preset (clang-14, -fsanitize=fuzzer,address,undefined,
#    HIL_FUZZ=ON) builds only these and registers one ~60 s run of each
#    (label fuzz): `cmake --workflow --preset fuzz`, run by tools/test. A
#    crash, sanitizer report, broken invariant, timeout or leak fails the test
#    and leaves the input in build/fuzz/tests/fuzz/artifacts/. New inputs go to
#    build/fuzz/tests/fuzz/corpus_NAME/, never into the committed corpus.
#  - Every other tree (host, asan; GCC) builds them with replay_main.cpp and
#    replays the committed corpus once (label unit): under the asan preset
#    that is the corpus under ASan + UBSan with GCC.
set(_fuzzers frame scenario sweep model_description)
set(HIL_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzz test runs (libFuzzer -max_total_time)")

if(HIL_FUZZ)
  add_custom_target(hil_fuzzers)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  foreach(_f ${_fuzzers})
    add_executable(${_f}_fuzzer ${_f}_fuzzer.cpp)
    target_link_options(${_f}_fuzzer PRIVATE -fsanitize=fuzzer)
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus_${_f})
    add_dependencies(hil_fuzzers ${_f}_fuzzer)
    add_test(NAME fuzz_${_f}_no_finding
      COMMAND ${_f}_fuzzer -max_total_time=${HIL_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
        -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${_f}-
        ${CMAKE_CURRENT_BINARY_DIR}/corpus_${_f} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_f})
    math(EXPR _timeout "${HIL_FUZZ_SECONDS} * 2 + 60")
    set_tests_properties(fuzz_${_f}_no_finding PROPERTIES LABELS fuzz TIMEOUT ${_timeout})
  endforeach()
else()
  foreach(_f ${_fuzzers})
    add_executable(${_f}_fuzzer_replay ${_f}_fuzzer.cpp replay_main.cpp)
    add_dependencies(hil_unit_tests ${_f}_fuzzer_replay)
    add_test(NAME fuzz_corpus_${_f}_replays
      COMMAND ${_f}_fuzzer_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_f})
    set_tests_properties(fuzz_corpus_${_f}_replays PROPERTIES LABELS unit TIMEOUT 120)
  endforeach()
endif()

foreach(_f ${_fuzzers})
  set(_t ${_f}_fuzzer)
  if(NOT HIL_FUZZ)
    set(_t ${_f}_fuzzer_replay)
  endif()
  target_link_libraries(${_t} PRIVATE hil_config hil_firmware_app hil_warnings)
  target_compile_definitions(${_t} PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(_f STREQUAL "sweep")
    target_link_libraries(${_t} PRIVATE hil_sweep_lib)
  endif()
  if(_f STREQUAL "model_description")
    target_link_libraries(${_t} PRIVATE hil_fmu)
  endif()
endforeach()

# The reproducer of Debian toml++ 3.3.0's __builtin_unreachable, as a
# scenario and inside a sweep spec: an error from every loader, no sanitizer
# report (each is in its loader's corpus too).
set(_scenario_fuzzer scenario_fuzzer_replay)
set(_sweep_fuzzer sweep_fuzzer_replay)
set(_repro_label unit)
if(HIL_FUZZ)
  set(_scenario_fuzzer scenario_fuzzer)
  set(_sweep_fuzzer sweep_fuzzer)
  set(_repro_label fuzz)
endif()
add_test(NAME fuzz_toml_unreachable_reproducer_is_an_error
  COMMAND ${_scenario_fuzzer} ${PROJECT_SOURCE_DIR}/tests/data/toml_unreachable.toml)
add_test(NAME fuzz_sweep_toml_unreachable_reproducer_is_an_error
  COMMAND ${_sweep_fuzzer} ${PROJECT_SOURCE_DIR}/tests/data/sweep_toml_unreachable.toml)
set_tests_properties(fuzz_toml_unreachable_reproducer_is_an_error
  fuzz_sweep_toml_unreachable_reproducer_is_an_error PROPERTIES
  ENVIRONMENT "HIL_FUZZ_EXPECT=error" LABELS ${_repro_label})
