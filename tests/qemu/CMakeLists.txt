# tests/qemu/: the STM32F405 images of the mcu build tree run under QEMU, and
# the checks that need that tree (label "qemu"). The host and mcu builds are
# separate trees; tools/test builds the mcu preset first. A missing image or
# tree fails the test with a message saying how to build it.
set(HIL_MCU_BUILD_DIR ${PROJECT_SOURCE_DIR}/build/mcu CACHE PATH
    "Build tree of the mcu preset whose images the qemu tests run")
set(_images ${HIL_MCU_BUILD_DIR}/firmware/platform/stm32/images)
# The STM32F205 (Cortex-M3, no FPU) tree of the mcu-m3 preset: the same SIL and
# PIL images, soft-float and fixed, run on QEMU's netduino2.
set(HIL_MCU_M3_BUILD_DIR ${PROJECT_SOURCE_DIR}/build/mcu-m3 CACHE PATH
    "Build tree of the mcu-m3 preset whose images the qemu tests run")
set(_m3_images ${HIL_MCU_M3_BUILD_DIR}/firmware/platform/stm32/images)

# hil_add_qemu_test(NAME STATUS IMAGE [ICOUNT] [IMAGES dir] [ARGS image-args...] [EXPECT regex...])
# Runs IMAGE (of IMAGES, default the mcu tree's) with tools/run-qemu; passes
# when it exits with STATUS and every extended regex matches a line of its output.
function(hil_add_qemu_test name status image)
  cmake_parse_arguments(Q "ICOUNT" "IMAGES" "ARGS;EXPECT" ${ARGN})
  if(NOT Q_IMAGES)
    set(Q_IMAGES ${_images})
  endif()
  set(_options)
  if(Q_ICOUNT)
    set(_options --icount)
  endif()
  add_test(NAME ${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_run.sh ${status}
            ${_options} ${Q_IMAGES}/${image} ${Q_ARGS} -- ${Q_EXPECT})
  set_tests_properties(${name} PROPERTIES LABELS qemu TIMEOUT 300)
endfunction()

hil_add_qemu_test(qemu_smoke_image_solves_eigen_system_and_exits_zero 0 hil-mcu-smoke.elf
  EXPECT "^eigen: x = 0\\.162679 0\\.349282 0\\.440191 0\\.889952"
         "^tanh\\(0\\.5f\\) = 0\\.46211"
         "^\\[hil\\] stack high-water: [0-9]+ of 8192 bytes; exit 0$")
hil_add_qemu_test(qemu_smoke_image_systick_releases_task_every_tick 0 hil-mcu-smoke.elf
  EXPECT "^systick: 5 ticks in 5 releases$")
hil_add_qemu_test(qemu_exit_status_of_image_reaches_host 42 hil-mcu-smoke.elf
  ARGS exit=42 EXPECT "exit 42$")
# 100 nops + call/return + one counter read: the counter counts instructions.
hil_add_qemu_test(qemu_tim2_counts_instructions_under_icount 0 hil-mcu-smoke.elf ICOUNT
  EXPECT "^counter: empty [0-9], call of 100 nops 10[2-9]$")

# No heap: every image's symbols are checked, and images that call malloc
# fail to build (without _sbrk at link time, with one at the nm check).
add_test(NAME mcu_images_link_no_heap
  COMMAND ${PROJECT_SOURCE_DIR}/tools/internal/check-no-heap ${HIL_MCU_BUILD_DIR})
add_test(NAME mcu_build_fails_when_image_calls_malloc
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_build_failure.sh ${HIL_MCU_BUILD_DIR}
          hil-mcu-heap-probe "undefined reference to `_sbrk'")
add_test(NAME mcu_build_fails_when_image_links_heap_through_own_sbrk
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_build_failure.sh ${HIL_MCU_BUILD_DIR}
          hil-mcu-heap-probe-sbrk "check-no-heap: .* links heap symbols")
set_tests_properties(mcu_images_link_no_heap mcu_build_fails_when_image_calls_malloc
  mcu_build_fails_when_image_links_heap_through_own_sbrk PROPERTIES LABELS qemu)
# An mcu tree without the host's hil-scenario-header stops configuring and
# says which tool and which cache variable (HIL_HOST_BUILD_DIR).
add_test(NAME mcu_configure_stops_without_host_scenario_header_tool
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_configure_failure.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(mcu_configure_stops_without_host_scenario_header_tool
  PROPERTIES LABELS qemu TIMEOUT 120)
# Two builds in one tree must not run at once.
set_tests_properties(mcu_build_fails_when_image_calls_malloc
  mcu_build_fails_when_image_links_heap_through_own_sbrk PROPERTIES RESOURCE_LOCK hil_mcu_build_tree)

# Size budgets (flash ≤ 64 KiB, static RAM ≤ 16 KiB per image) and the
# measured stack high-water mark within its region.
add_test(NAME mcu_images_fit_flash_ram_and_stack_budgets
  COMMAND ${PROJECT_SOURCE_DIR}/tools/size-report ${HIL_MCU_BUILD_DIR})
set_tests_properties(mcu_images_fit_flash_ram_and_stack_budgets PROPERTIES LABELS qemu TIMEOUT 900)

# Software-in-the-loop on the target against the host's double build, the
# paper's Example 1 over its full 100 s (1e6 periods at 10 kHz):
#  - float: max |x̄_mcu − x̄_host| ≤ 1e-4 rad, never saturating;
#  - fixed (common/fixed ControlFixed: Q15.16 signals, Q32 integrator): max |x̄ diff| ≤ 5e-4
#    rad (documented bound: Q16's LSB is 1.5e-5 rad and the worst difference sits in the
#    first 0.05 s transient, where |x̄| ~ 0.4 rad), never saturating, RMS x̄ after 5 s at
#    most 2× the double build's (measured: 2.05e-4 rad at t = 0.03 s, RMS ratio 0.997).
# Outputs (trajectory, figures, instructions per step) stay in
# ${CMAKE_CURRENT_BINARY_DIR}/sil_<scalar>/.
if(TARGET hil-sim)
  foreach(_scalar float fixed)
    set(_limits --max-xbar-diff 1e-4)
    if(_scalar STREQUAL "fixed")
      set(_limits --max-xbar-diff 5e-4 --max-rms-ratio 2)
    endif()
    add_test(NAME qemu_sil_${_scalar}_example1_tracks_like_host_double
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sil_vs_host.sh $<TARGET_FILE:hil-sim>
              ${PROJECT_SOURCE_DIR}/scenarios/paper/example1.toml
              ${_images}/hil-mcu-sil-${_scalar}.elf
              ${CMAKE_CURRENT_BINARY_DIR}/sil_${_scalar} ${_limits})
    set_tests_properties(qemu_sil_${_scalar}_example1_tracks_like_host_double PROPERTIES
      LABELS qemu TIMEOUT 1500)
  endforeach()
endif()

# The controller image boots, names its compiled-in node and rate (Example 1:
# node 0, 10 kHz), finds no RCC (QEMU leaves it unimplemented: HSERDY never
# sets, the clock tree stays on HSI), starts bxCAN with the bit timing of a
# 16 MHz APB1 and, QEMU having no CAN model, reports the initialisation
# timeout (INAK never set) and exits with 3. The same on the F205 (mcu-m3).
set(_firmware_expect
  "^\\[hil\\] hil-mcu-firmware: example1, node 0, 10000 Hz$"
  "^\\[hil\\] clock: HSI HCLK 16 MHz, APB1 16 MHz, APB2 16 MHz \\(HSE not ready\\)$"
  "^\\[hil\\] bxCAN init failed: status 1 "
  "^\\[hil\\] stack high-water: [0-9]+ of 8192 bytes; exit 3$")
hil_add_qemu_test(qemu_firmware_image_reports_missing_can_controller 3 hil-mcu-firmware.elf
  EXPECT ${_firmware_expect})
hil_add_qemu_test(qemu_m3_firmware_image_reports_missing_can_controller 3 hil-mcu-firmware.elf
  IMAGES ${_m3_images} EXPECT ${_firmware_expect})

# Beside every .elf the build writes the .bin and .hex a flashing tool takes,
# with exactly the .elf's flash contents (objcopy again, cmp), in both trees.
add_test(NAME mcu_images_bin_and_hex_match_elf
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bin_hex_match_elf.sh arm-none-eabi-objcopy ${HIL_MCU_BUILD_DIR})
add_test(NAME mcu_m3_images_bin_and_hex_match_elf
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bin_hex_match_elf.sh arm-none-eabi-objcopy
          ${HIL_MCU_M3_BUILD_DIR})
set_tests_properties(mcu_images_bin_and_hex_match_elf mcu_m3_images_bin_and_hex_match_elf
  PROPERTIES LABELS qemu TIMEOUT 120)
# tools/flash without a probe (a serial number no probe has): exit 4 and a
# message within its timeout, never a hang; its --help and a bogus flag. No
# image needed (label unit).
add_test(NAME flash_tool_without_probe_fails_fast_with_message
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/flash_without_probe.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(flash_tool_without_probe_fails_fast_with_message
  PROPERTIES LABELS unit TIMEOUT 180)

# Processor in the loop (tools/run-pil: QEMU's USART as an SLCAN line, slcanpty
# or slcand + cangw, and hil-plant on vcan0 inside User-Mode Linux). Short
# runs: the serial path costs 2.5-7 ms per period here (slcand + the image's
# WFI wait; QEMU hands the USART one byte per main-loop turn), so CI runs the
# first 2 s (fixed, faults injected on the serial side:
# counted, never applied) and 1 s (float: bit-identical since the float law
# sums Xᵀθ̂ in one written order on both sides); the 10 s runs of the acceptance
# are `tests/qemu/pil_test.py --duration 10` (docs/mcu.md has the figures).
add_test(NAME qemu_pil_lockstep_example2_fixed_bit_identical_to_sim_with_faults_injected
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pil_test.py --root ${PROJECT_SOURCE_DIR}
          --scalar fixed --duration 2 --inject-faults)
add_test(NAME qemu_pil_lockstep_example2_float_bit_identical_to_sim
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pil_test.py --root ${PROJECT_SOURCE_DIR}
          --scalar float --duration 1)
set_tests_properties(qemu_pil_lockstep_example2_fixed_bit_identical_to_sim_with_faults_injected
  qemu_pil_lockstep_example2_float_bit_identical_to_sim PROPERTIES
  LABELS qemu TIMEOUT 900 RUN_SERIAL ON)
# Example 1 at 10 kHz, float on the M4F, the first 2 s (20 000 periods):
# log.csv bit-identical to hil-sim --scalar float (the float law adds in the
# same order on both sides; the acceptance bound is max |x̄ - hil-sim float|
# ≤ 1e-6 rad), and the frames candump recorded decode to the
# run's log (one State and one Command per period, the wire integers of the
# logged x, ẋ and u). The image for example1 is built in
# build/mcu-pil/example1 by run-pil. 168 s here (153 periods per second, load
# ~6; 264 s at 82.5 periods per second on the slcanpty + polling path).
add_test(NAME qemu_pil_lockstep_example1_10khz_float_2s_bit_identical_to_sim_candump_is_log
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pil_test.py --root ${PROJECT_SOURCE_DIR}
          --scenario scenarios/paper/example1.toml --scalar float --duration 2 --candump)
set_tests_properties(qemu_pil_lockstep_example1_10khz_float_2s_bit_identical_to_sim_candump_is_log
  PROPERTIES LABELS qemu TIMEOUT 1800 RUN_SERIAL ON)

# The FPU-less target: the mcu-m3 tree (STM32F205, Cortex-M3,
# soft-float) on QEMU's netduino2. Start-up without an FPU, the same size
# budgets, no heap, fixed point cheaper than soft-float (both measured in the
# same run), and PIL lockstep bit-identical to hil-sim --scalar fixed (a short
# run; the 10 s acceptance run: pil_test.py --target m3 --duration 10).
hil_add_qemu_test(qemu_m3_smoke_image_starts_without_fpu_and_exits_zero 0 hil-mcu-smoke.elf
  IMAGES ${_m3_images}
  EXPECT "^hil-mcu-smoke: STM32F205 \\(Cortex-M3, soft-float\\) image up$"
         "^eigen: x = 0\\.162679 0\\.349282 0\\.440191 0\\.889952"
         "^systick: 5 ticks in 5 releases$"
         "^\\[hil\\] stack high-water: [0-9]+ of 8192 bytes; exit 0$")
add_test(NAME mcu_m3_images_link_no_heap
  COMMAND ${PROJECT_SOURCE_DIR}/tools/internal/check-no-heap ${HIL_MCU_M3_BUILD_DIR})
# peer_wait=0.05: the PIL images' wait for an adapter costs ~1 min of wall
# time per 0.5 s virtual under -icount here; the stack path is the same.
add_test(NAME mcu_m3_images_fit_flash_ram_and_stack_budgets
  COMMAND ${PROJECT_SOURCE_DIR}/tools/size-report --image-args "duration=0.5 rows=0 peer_wait=0.05"
          ${HIL_MCU_M3_BUILD_DIR})
add_test(NAME mcu_m3_fixed_step_and_task_period_cost_fewer_instructions_than_soft_float
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/instruction_costs.py
          --root ${PROJECT_SOURCE_DIR} --build ${HIL_MCU_M3_BUILD_DIR} --fixed-below-float)
set_tests_properties(mcu_m3_images_link_no_heap mcu_m3_images_fit_flash_ram_and_stack_budgets
  mcu_m3_fixed_step_and_task_period_cost_fewer_instructions_than_soft_float
  PROPERTIES LABELS qemu TIMEOUT 900)
add_test(NAME qemu_pil_m3_lockstep_example2_fixed_bit_identical_to_sim
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pil_test.py --root ${PROJECT_SOURCE_DIR}
          --scalar fixed --duration 1 --target m3)
set_tests_properties(qemu_pil_m3_lockstep_example2_fixed_bit_identical_to_sim PROPERTIES
  LABELS qemu TIMEOUT 900 RUN_SERIAL ON)

# Instructions per step on the M4F (Example 1, first 0.5 s, -icount shift=0;
# deterministic): the float control step (ControlLaw::Compute on the
# measurement in S, as the task runs it) within 400 (366 measured), the whole
# float task period within 1,200 (995 measured) and fixed (2716 / 3482) ~10 %
# above the figures of docs/mcu.md, so a regression fails here.
add_test(NAME mcu_step_and_task_period_within_instruction_budgets
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/instruction_costs.py
          --root ${PROJECT_SOURCE_DIR} --build ${HIL_MCU_BUILD_DIR}
          --max float.control_step=400 --max float.task_period=1100
          --max fixed.control_step=3000 --max fixed.task_period=3830)
set_tests_properties(mcu_step_and_task_period_within_instruction_budgets
  PROPERTIES LABELS qemu TIMEOUT 900)

# The M3's SIL images (soft-float; fixed point) print the M4F's trajectory and
# figures over Example 1's first 2 s (20 000 periods), row for row.
foreach(_scalar float fixed)
  add_test(NAME qemu_m3_sil_${_scalar}_same_trajectory_as_m4f
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/same_trajectory.sh ${_images}/hil-mcu-sil-${_scalar}.elf
            ${_m3_images}/hil-mcu-sil-${_scalar}.elf duration=2)
  set_tests_properties(qemu_m3_sil_${_scalar}_same_trajectory_as_m4f PROPERTIES LABELS qemu TIMEOUT 600)
endforeach()

# Benchmark (printed figures): PIL lockstep periods per second beside vcan
# lockstep's (hil-firmware) in the same UML boot, and the serial path's share
# of a PIL period; fixed point, first 1 s of Example 2 (both logs identical).
add_test(NAME bench_pil_lockstep_throughput_beside_vcan_same_boot
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pil_throughput.py --root ${PROJECT_SOURCE_DIR}
          --scalar fixed --duration 1)
set_tests_properties(bench_pil_lockstep_throughput_beside_vcan_same_boot PROPERTIES
  LABELS "bench;qemu" TIMEOUT 900 RUN_SERIAL ON)
