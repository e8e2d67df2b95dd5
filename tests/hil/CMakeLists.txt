# End-to-end HIL tests on vcan0 (label vcan: tools/internal/ctest-vcan runs them inside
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
# The real-time acceptance, event-triggered at 1 kHz, 60 s each: SP-SD with latency
# compensation on (the firmware's measured L) and Z00 in the same conditions, against a
# minimal paced vcan round trip of this boot (before and after). One retry only when the
# host starved the VM during the attempt (the plant's own timer wake p99 above a period).
# The runs stay in realtime_out for timing_vcan_overruns_within_1pct (tests/timing).
add_test(NAME hil_realtime_example2_spsd_z00_60s
         COMMAND /usr/bin/python3 ${_hil} realtime ${_paper}/example2_spsd.toml 60
                 --z00 ${_paper}/example2_z00.toml --out ${CMAKE_CURRENT_BINARY_DIR}/realtime_out)
# Latency compensation on, lockstep: still bit-identical to hil-sim (same law, same L).
add_test(NAME hil_lockstep_example2_spsd_compensated_bit_identical_to_sim
         COMMAND /usr/bin/python3 ${_hil} lockstep
                 ${PROJECT_SOURCE_DIR}/scenarios/variants/example2_spsd_compensated.toml 10)
add_test(NAME hil_lockstep_example2_spsd_fixed_point_bit_identical_to_sim
         COMMAND /usr/bin/python3 ${_hil} lockstep ${_paper}/example2_spsd.toml 15 --scalar fixed)
# Example 1 needs 10 kHz, which neither a real CAN bus (270 % load) nor UML's
# real time sustains: run it at 1 kHz, report error, latency, deadline misses
# and the bus load; no acceptance gate. The overrun safe state is off here so
# the report shows the controller under this host's jitter (the misses are
# still counted and reported).
add_test(NAME hil_realtime_example1_report_at_sustained_rate
         COMMAND /usr/bin/python3 ${_hil} realtime ${_paper}/example1.toml 10 --rate 1000 --report
                 --no-overrun-safe-state)
add_test(NAME hil_faults_cansend_changes_delta_bad_frames_ignored
         COMMAND /usr/bin/python3 ${_hil} faults ${_paper}/example2_spsd.toml 10)
set_tests_properties(
  hil_lockstep_example2_spsd_bit_identical_to_sim hil_lockstep_example2_z00_bit_identical_to_sim
  hil_lockstep_example1_first_35s_bit_identical_to_sim
  hil_lockstep_example2_spsd_compensated_bit_identical_to_sim
  hil_faults_cansend_changes_delta_bad_frames_ignored
  hil_lockstep_example2_spsd_fixed_point_bit_identical_to_sim
  hil_realtime_example1_report_at_sustained_rate
  PROPERTIES LABELS vcan SKIP_RETURN_CODE 77 TIMEOUT 1200)
set_tests_properties(hil_realtime_example2_spsd_z00_60s
                     PROPERTIES LABELS vcan SKIP_RETURN_CODE 77 TIMEOUT 1500)
# Stimuli over vcan0, lockstep, 10 s each: a CSV table reference (the firmware
# reads the rows itself; the float law), and the sensor stage's seeded dropouts and
# noise: bit-identical to hil-sim.
set(_stimuli ${PROJECT_SOURCE_DIR}/scenarios/stimuli)
add_test(NAME hil_lockstep_stimuli_table_float_bit_identical_to_sim
         COMMAND /usr/bin/python3 ${_hil} lockstep ${_stimuli}/table.toml 10 --scalar float)
add_test(NAME hil_lockstep_stimuli_sensor_dropout_bit_identical_to_sim
         COMMAND /usr/bin/python3 ${_hil} lockstep ${_stimuli}/sensor_dropout.toml 10)
add_test(NAME hil_lockstep_stimuli_sensor_noise_bit_identical_to_sim
         COMMAND /usr/bin/python3 ${_hil} lockstep ${_stimuli}/sensor_noise.toml 10)
set_tests_properties(
  hil_lockstep_stimuli_table_float_bit_identical_to_sim
  hil_lockstep_stimuli_sensor_dropout_bit_identical_to_sim
  hil_lockstep_stimuli_sensor_noise_bit_identical_to_sim
  PROPERTIES LABELS vcan SKIP_RETURN_CODE 77 TIMEOUT 600)
# tools/demo, short: table + comparison PNG, lockstep bit-identity, the
# refusal of a real-time rate the environment cannot hold.
add_test(NAME hil_demo_short_table_and_figure
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.py
                 --root ${PROJECT_SOURCE_DIR} --duration 8)
set_tests_properties(hil_demo_short_table_and_figure PROPERTIES LABELS vcan TIMEOUT 1200)
# The bus record is complete or the run says it is not: candump stalled 4 s
# (record complete), candump killed (incomplete, both numbers, exit 1).
add_test(NAME hil_bus_record_stalled_or_killed_recorder
         COMMAND /usr/bin/python3 ${_hil} record ${_paper}/example2_spsd.toml 10)
set_tests_properties(hil_bus_record_stalled_or_killed_recorder PROPERTIES LABELS vcan
                     TIMEOUT 600)
# Link faults: the seeded fault stage in lockstep (bit-identical to
# hil-sim, 10 % loss), kill -9 of the firmware (the plant's supervision), a
# 100 ms outage in real time, floods on unrelated and on the protocol's ids.
set(_faults ${CMAKE_CURRENT_SOURCE_DIR}/link_faults_test.py --bin ${PROJECT_BINARY_DIR}/bin
    --root ${PROJECT_SOURCE_DIR})
set(_loss10 ${PROJECT_SOURCE_DIR}/scenarios/variants/example2_spsd_loss10.toml)
add_test(NAME hil_faults_loss10_lockstep_repeats_and_matches_sim
         COMMAND /usr/bin/python3 ${_faults} loss ${_loss10} ${_paper}/example2_spsd.toml 10)
add_test(NAME hil_faults_firmware_killed_plant_torque_off_within_n
         COMMAND /usr/bin/python3 ${_faults} kill ${_loss10} 10)
add_test(NAME hil_faults_realtime_outage_100ms_safe_and_recovers
         COMMAND /usr/bin/python3 ${_faults} outage ${_loss10} 6)
add_test(NAME hil_faults_floods_never_diverge_silently
         COMMAND /usr/bin/python3 ${_faults} flood ${_paper}/example2_spsd.toml 10)
set_tests_properties(
  hil_faults_loss10_lockstep_repeats_and_matches_sim
  hil_faults_firmware_killed_plant_torque_off_within_n
  hil_faults_realtime_outage_100ms_safe_and_recovers
  PROPERTIES LABELS vcan SKIP_RETURN_CODE 77 TIMEOUT 1200)
# The flood acceptance: each flood paced at what a 1 Mbit/s CAN bus carries
# (8 frames per ms at most; 1.3-3.4 k frames/s reached under UML), not
# cangen -g 0, which starves User-Mode Linux's single CPU; the forged stops
# go out from one raw socket. 80-460 s under UML (idle vs loaded).
set_tests_properties(hil_faults_floods_never_diverge_silently
                     PROPERTIES LABELS vcan SKIP_RETURN_CODE 77 TIMEOUT 1200)
# Crash-safe records (docs/records.md): kill -9 of either process, lockstep and
# real time, leaves every period up to <= 100 ms before the kill as complete rows;
# SIGTERM/SIGINT end both with exit 130 and complete outputs.
set(_records ${CMAKE_CURRENT_SOURCE_DIR}/records_test.py --bin ${PROJECT_BINARY_DIR}/bin
    --root ${PROJECT_SOURCE_DIR})
foreach(_mode lockstep realtime)
  add_test(NAME hil_records_kill9_${_mode}_keeps_rows
           COMMAND /usr/bin/python3 ${_records} kill ${_mode} ${_paper}/example2_spsd.toml)
  add_test(NAME hil_records_sigterm_sigint_${_mode}_complete_outputs
           COMMAND /usr/bin/python3 ${_records} signal ${_mode} ${_paper}/example2_spsd.toml)
  set_tests_properties(hil_records_kill9_${_mode}_keeps_rows
                       hil_records_sigterm_sigint_${_mode}_complete_outputs
                       PROPERTIES LABELS vcan TIMEOUT 300)
endforeach()
# Off vcan0: tools/run-hil --iface vcan1 in lockstep (tools/vcan brings vcan1 up in the
# same kernel) is byte-identical to hil-sim, with nothing on vcan0 meanwhile.
add_test(NAME hil_lockstep_on_vcan1_bit_identical_nothing_on_vcan0
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/iface_test.py
                 --bin ${PROJECT_BINARY_DIR}/bin --root ${PROJECT_SOURCE_DIR}
                 ${_paper}/example2_spsd.toml 2)
set_tests_properties(hil_lockstep_on_vcan1_bit_identical_nothing_on_vcan0
                     PROPERTIES LABELS vcan TIMEOUT 600)
# Live faults through tools/run-hil's own hook, inside the run's boot: --fault-at 3:0.5 and
# --fault-at 6:--clear over 10 s of lockstep, both seen in log.csv's Δ, in the bus record
# and in the plant's applied count; bad requests exit 2 before anything runs.
add_test(NAME hil_live_fault_at_delta_then_clear_in_log
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/live_fault_test.py
                 --bin ${PROJECT_BINARY_DIR}/bin --root ${PROJECT_SOURCE_DIR}
                 ${_paper}/example2_spsd.toml 10)
set_tests_properties(hil_live_fault_at_delta_then_clear_in_log
                     PROPERTIES LABELS vcan TIMEOUT 600)
# The fault hook's logic without a bus: request checks, timed sends, counters, the inbox.
add_test(NAME hil_live_fault_hook_requests_counters_inbox
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/live_fault_unit_test.py
                 --root ${PROJECT_SOURCE_DIR})
set_tests_properties(hil_live_fault_hook_requests_counters_inbox PROPERTIES LABELS unit)
# Real time states its margin: tools/realtime-report's verdicts and words on synthetic runs,
# hil-plant/run-hil refusing a bad --latency (unit); Example 2 in real time with a hold
# past the design check's edge, without compensation (outside, exit 6) and with it
# (inside at p50), 12 s each (vcan).
add_test(NAME hil_margin_report_verdicts_and_words
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/margin_report_test.py
                 --root ${PROJECT_SOURCE_DIR} --bin ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(hil_margin_report_verdicts_and_words PROPERTIES LABELS unit TIMEOUT 120)
add_test(NAME hil_margin_realtime_example2_injected_latency_past_the_edge
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/margin_vcan_test.py
                 --root ${PROJECT_SOURCE_DIR} --bin ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(hil_margin_realtime_example2_injected_latency_past_the_edge
                     PROPERTIES LABELS vcan TIMEOUT 900)
