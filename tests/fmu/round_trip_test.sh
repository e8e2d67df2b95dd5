#!/usr/bin/env bash
# The bench's plant exported as an FMU and imported back ([plant.fmu] with
# plant_parameters = true, the FMU's own actuator off): hil-sim's log.csv is
# bit-identical to the native plant's on Examples 1 and 2 (double and fixed
# point); the FMU plant's run costs at most 1.5x the native one (median of
# five interleaved runs, same machine, same moment). Then hil-sim and
# hil-fmu on FMUs that fail: the exit codes and messages.
#   round_trip_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
bin=$build/bin fmu=$build/fmu/hil_plant.fmu fmus=$build/tests/fmu/fmus
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

with_fmu() {  # SCENARIO OUT [extra TOML lines]: the scenario with [plant.fmu] appended
  cp "$1" "$2"
  printf '\n[plant.fmu]\npath = "%s"\nplant_parameters = true\n[plant.fmu.parameters]\nactuator = 0\n%s\n' \
    "$fmu" "${3:-}" >> "$2"
}

for ex in example1 example2_spsd; do
  with_fmu "$src/scenarios/paper/$ex.toml" "$work/$ex.toml"
  for scalar in double fixed; do
    "$bin/hil-sim" "$src/scenarios/paper/$ex.toml" --quiet --scalar $scalar --out "$work/native" >/dev/null
    "$bin/hil-sim" "$work/$ex.toml" --quiet --scalar $scalar --out "$work/fmu" >/dev/null
    cmp "$work/native/log.csv" "$work/fmu/log.csv" || fail "$ex $scalar: log.csv differs"
    echo "ok: $ex $scalar: FMU plant bit-identical to the native plant ($(wc -l < "$work/fmu/log.csv") rows)"
  done
done

# Cost: Example 2, 120 s simulated, interleaved; CPU time (user + system, in
# ms: less sensitive than wall time to what else the machine runs).
timed() {  # SCENARIO -> CPU milliseconds
  local TIMEFORMAT='%3U %3S' t
  t=$( { time "$bin/hil-sim" "$1" --quiet --duration 120 --out "$work/cost" >/dev/null; } 2>&1 )
  awk '{ printf "%d", ($1 + $2) * 1000 }' <<< "$t"
}
nat=() fm=()
for i in 1 2 3 4 5; do
  nat+=("$(timed "$src/scenarios/paper/example2_spsd.toml")")
  fm+=("$(timed "$work/example2_spsd.toml")")
done
median() { printf '%s\n' "$@" | sort -n | sed -n 3p; }
n=$(median "${nat[@]}") f=$(median "${fm[@]}")
ratio=$(awk -v f="$f" -v n="$n" 'BEGIN { printf "%.3f", f / n }')
echo "cost: native ${n} ms, FMU plant ${f} ms of CPU (median of 5): ratio $ratio"
awk -v r="$ratio" 'BEGIN { exit !(r <= 1.5) }' || fail "the FMU plant costs ${ratio}x the native one (> 1.5)"

# A plant FMU whose fmi2DoStep fails mid-run: exit 5, the message names the
# FMU and the cause, the rows before it kept in log.csv, no metrics.json.
cp "$src/scenarios/paper/example2_spsd.toml" "$work/pendulum.toml"
printf '\n[plant.fmu]\npath = "%s"\ntorque_input = "tau_Nm"\n[plant.fmu.parameters]\nfail_at_s = 2.0\n' \
  "$fmus/pendulum.fmu" >> "$work/pendulum.toml"
set +e
"$bin/hil-sim" "$work/pendulum.toml" --quiet --duration 5 --out "$work/pend" > "$work/out.txt" 2>&1
rc=$?
set -e
[[ $rc -eq 5 ]] || { cat "$work/out.txt"; fail "failing FMU: exit $rc, expected 5"; }
grep -q "the plant FMU failed: .*pendulum.fmu.*fmi2DoStep at t = 2.*fail_at_s reached" "$work/out.txt" ||
  { cat "$work/out.txt"; fail "failing FMU: message"; }
[[ -s $work/pend/log.csv && ! -e $work/pend/metrics.json ]] || fail "failing FMU: log.csv missing or a metrics.json written"
rows=$(($(wc -l < "$work/pend/log.csv") - 1))
[[ $rows -ge 1900 ]] || fail "failing FMU: only $rows rows kept before t = 2 s"
echo "ok: failing FMU: exit 5, message names it, $rows rows kept"

# Bad FMUs and variables are the scenario's errors: exit 2 before anything runs.
cp "$src/scenarios/paper/example2_spsd.toml" "$work/bad.toml"
printf '\n[plant.fmu]\npath = "%s"\n' "$fmus/no_do_step.fmu" >> "$work/bad.toml"
set +e
"$bin/hil-sim" "$work/bad.toml" --quiet --out "$work/bad" > "$work/out.txt" 2>&1; rc=$?
set -e
[[ $rc -eq 2 ]] && grep -q "does not export fmi2DoStep" "$work/out.txt" ||
  { cat "$work/out.txt"; fail "bad FMU: exit $rc"; }
cp "$src/scenarios/paper/example2_spsd.toml" "$work/bad.toml"
printf '\n[plant.fmu]\npath = "missing.fmu"\n' >> "$work/bad.toml"
set +e
"$bin/hil-sim" "$work/bad.toml" --quiet --out "$work/bad" > "$work/out.txt" 2>&1; rc=$?
set -e
[[ $rc -eq 2 ]] && grep -q "plant.fmu.path: .*missing.fmu': no such FMU file" "$work/out.txt" ||
  { cat "$work/out.txt"; fail "missing FMU: exit $rc"; }
set +e
"$bin/hil-fmu" run "$fmus/fmi1.fmu" > "$work/out.txt" 2>&1; rc=$?
set -e
[[ $rc -eq 2 ]] && grep -q "FMI 2.0 FMUs only" "$work/out.txt" || fail "hil-fmu on an FMI 1.0 FMU: exit $rc"
echo "ok: bad FMUs exit 2 with the cause"
