# The paper's claims as a hil-test suite (docs/hil_test.md): the suite passes in sim
# (label unit) and its lockstep cases pass over vcan0 (label vcan); a worse law fails
# exactly the checks naming the claim it breaks; bad test files exit 2 with nothing
# run; the JUnit XML reads back in xml.etree with the console's counts; the HTML
# report renders in headless Chromium.
set(_claims /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/claims_test.py
    --bin ${PROJECT_BINARY_DIR}/bin --root ${PROJECT_SOURCE_DIR})
set(_out ${CMAKE_CURRENT_BINARY_DIR})
set(_z00_law "controller={ kind = \"z00\", beta_s_rad = 1.0, restoring = \"sin\", z00 = { k1 = 30.0, k2 = 3.0, k_a = 20.0, epsilon = 0.5, phi_max = 1.0 } }")

add_test(NAME claims_suite_passes_in_sim_junit_agrees_with_console
         COMMAND ${_claims} suite --mode sim --out ${_out}/sim)
add_test(NAME claims_worse_law_ka_zero_fails_only_the_adaptation_claim
         COMMAND ${_claims} worse-law --out ${_out}/worse_ka0
                 --set "controller.spsd.k_a=[0,0,0,0]" --file tests/claims/example2_spsd.toml
                 --expect-fail spsd_rms_after_5s)
add_test(NAME claims_worse_law_z00_in_place_of_spsd_fails_the_spsd_claims
         COMMAND ${_claims} worse-law --out ${_out}/worse_z00 --set ${_z00_law}
                 --file tests/claims/example2_spsd.toml
                 --expect-fail spsd_never_saturates,spsd_error_smaller_than_z00,spsd_rms_after_5s)
add_test(NAME hil_test_bad_files_exit_2_nothing_run
         COMMAND ${_claims} bad --out ${_out}/bad)
add_test(NAME hil_test_html_report_renders_in_headless_chromium
         COMMAND ${_claims} html --out ${_out}/html)
set_tests_properties(
  claims_suite_passes_in_sim_junit_agrees_with_console
  claims_worse_law_ka_zero_fails_only_the_adaptation_claim
  claims_worse_law_z00_in_place_of_spsd_fails_the_spsd_claims
  hil_test_bad_files_exit_2_nothing_run hil_test_html_report_renders_in_headless_chromium
  PROPERTIES LABELS unit TIMEOUT 300)
set_tests_properties(hil_test_html_report_renders_in_headless_chromium
                     PROPERTIES SKIP_RETURN_CODE 77)

# Over vcan0 (inside tools/vcan's session under ctest-vcan: no extra boot): the cases
# naming lockstep, 4-5 s each (~2.5 min under UML at a load of 5).
add_test(NAME claims_suite_passes_in_lockstep_over_vcan
         COMMAND ${_claims} suite --mode lockstep --out ${_out}/lockstep)
set_tests_properties(claims_suite_passes_in_lockstep_over_vcan PROPERTIES LABELS vcan
                     TIMEOUT 900)
# The programs the unit-labelled tests above run (the asan preset builds only these).
add_dependencies(hil_unit_tests hil-test hil-sim)
