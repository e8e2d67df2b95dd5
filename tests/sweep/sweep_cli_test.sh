#!/usr/bin/env bash
# hil-sweep on bad input: exit 2 with the file, the key and the reason, and
# nothing written; a good spec runs and --list expands it.
#   tests/sweep/sweep_cli_test.sh BUILD/bin/hil-sweep SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
tmp=$(mktemp -d /tmp/sweep-cli.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fails=0

# expect_bad NAME EXPECTED_TEXT SPEC_TEXT [FLAGS...]
expect_bad() {
  local name=$1 want=$2 text=$3
  shift 3
  printf '%s' "$text" >"$tmp/$name.toml"
  set +e
  "$bin" "$tmp/$name.toml" --out "$tmp/out-$name" "$@" >"$tmp/$name.out" 2>&1
  local rc=$?
  set -e
  if [[ $rc -ne 2 ]] || ! grep -qF -- "$want" "$tmp/$name.out" || [[ -e $tmp/out-$name ]]; then
    echo "FAIL $name: exit $rc (want 2), output: $(cat "$tmp/$name.out")"
    fails=$((fails + 1))
  else
    echo "ok   $name: $(head -n1 "$tmp/$name.out")"
  fi
}

base="base = \"$src/scenarios/paper/example2_spsd.toml\""
axis=$'[[axis]]\nname = "delta_min"\nvalues = [0.5]\n'
expect_bad unknown_key "$tmp/unknown_key.toml: speed: unknown key" "$base"$'\nspeed = 1\n'"$axis"
expect_bad unknown_axis "axis[0].name: unknown axis \"wind\"" "$base"$'\n[[axis]]\nname = "wind"\nvalues = [1]\n'
expect_bad empty_axis "axis[0].values: empty" "$base"$'\n[[axis]]\nname = "delta_min"\nvalues = []\n'
expect_bad bad_distribution "axis[0].distribution: must be" "$base"$'\n[[axis]]\nname = "beta_ratio"\ndistribution = "gamma"\nsamples = 2\n'
expect_bad no_base "base: missing" "$axis"
expect_bad base_missing "base: cannot use \"$tmp/nope.toml\"" $'base = "nope.toml"\n'"$axis"
# A run the scenario rules reject: the base file, the run, the scenario key.
expect_bad bad_run "(sweep run 1, spsd, delta_min = 0): fault.delta_min" "$base"$'\n[[axis]]\nname = "delta_min"\nvalues = [0.5, 0]\n'
expect_bad bad_flags "--chunk and --chunks go together" "$base"$'\n'"$axis" --chunk 1

# The pattern toml++ 3.3.0 reaches __builtin_unreachable on, in a sweep spec:
# refused by the character guard (its message, not toml++'s syntax error)
# with the file, the line and column and the reason; under the asan preset
# UBSan would report the unreachable branch if toml++ ever saw it.
repro=$src/tests/data/sweep_toml_unreachable.toml
set +e
"$bin" "$repro" --out "$tmp/out-repro" >"$tmp/repro.out" 2>&1
rc=$?
set -e
want="$repro: line 5, column 15: non-ASCII character outside a comment or a string"
if [[ $rc -ne 2 ]] || ! grep -qF -- "$want" "$tmp/repro.out" || grep -q 'syntax error' "$tmp/repro.out" ||
  [[ -e $tmp/out-repro ]]; then
  echo "FAIL toml_unreachable: exit $rc (want 2), output: $(cat "$tmp/repro.out")"
  fails=$((fails + 1))
else
  echo "ok   toml_unreachable: $(head -n1 "$tmp/repro.out")"
fi

# A good spec: --list has one line per run, the run writes sweep.csv.
printf '%s\nduration_s = 1.0\n%s' "$base" "$axis" >"$tmp/good.toml"
[[ $("$bin" "$tmp/good.toml" --list | wc -l) -eq 2 ]] || { echo "FAIL list"; fails=$((fails + 1)); }
"$bin" "$tmp/good.toml" --out "$tmp/good" --quiet >/dev/null
[[ $(wc -l <"$tmp/good/sweep.csv") -eq 2 ]] || { echo "FAIL good run"; fails=$((fails + 1)); }
# --merge without its shards: exit 5, the missing index named, no table.
set +e
"$bin" "$tmp/good.toml" --merge "$tmp/good" --chunks 1 >"$tmp/merge.out" 2>&1
rc=$?
set -e
if [[ $rc -ne 5 ]] || ! grep -q 'shard-0.csv: missing' "$tmp/merge.out" || [[ -e $tmp/good/sweep.csv ]]; then
  echo "FAIL merge without shards: exit $rc: $(cat "$tmp/merge.out")"
  fails=$((fails + 1))
fi
[[ $fails -eq 0 ]] && echo "sweep_cli_test: all passed"
exit $((fails > 0))
