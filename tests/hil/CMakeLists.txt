# End-to-end HIL tests on vcan0 (label vcan: tools/ctest-vcan runs them inside
# User-Mode Linux where the host kernel has no CAN). Each runs hil-firmware and
# hil-plant as separate processes.
set(_hil ${CMAKE_CURRENT_SOURCE_DIR}/hil_test.py --bin ${PROJECT_BINARY_DIR}/bin
    --root ${PROJECT_SOURCE_DIR})
set(_paper ${PROJECT_SOURCE_DIR}/scenarios/paper)

add_test(NAME hil_lockstep_example2_spsd_bit_identical_to_sim
         COMMAND /usr/bin/python3 ${_hil} lockstep ${_paper}/example2_spsd.toml 60 --candump)
add_test(NAME hil_lockstep_example2_z00_bit_identical_to_sim
         COMMAND /usr/bin/python3 ${_hil} lockstep ${_paper}/example2_z00.toml 60)
add_test(NAME hil_lockstep_example1_first_35s_bit_identical_to_sim
         COMMAND /usr/bin/python3 ${_hil} lockstep ${_paper}/example1.toml 35)
add_test(NAME hil_realtime_example2_spsd_20s
         COMMAND /usr/bin/python3 ${_hil} realtime ${_paper}/example2_spsd.toml 20)
add_test(NAME hil_faults_cansend_changes_delta_bad_frames_ignored
         COMMAND /usr/bin/python3 ${_hil} faults ${_paper}/example2_spsd.toml 10)
set_tests_properties(
  hil_lockstep_example2_spsd_bit_identical_to_sim hil_lockstep_example2_z00_bit_identical_to_sim
  hil_lockstep_example1_first_35s_bit_identical_to_sim hil_realtime_example2_spsd_20s
  hil_faults_cansend_changes_delta_bad_frames_ignored
  PROPERTIES LABELS vcan SKIP_RETURN_CODE 77 TIMEOUT 1200)
