#!/usr/bin/env bash
# Builds TARGET in the mcu build tree DIR and passes only when the build
# fails for the expected reason (REGEX in the build output), so a missing
# build tree or an unrelated error does not count as a pass.
#   expect_build_failure.sh DIR TARGET REGEX
set -uo pipefail
dir=$1 target=$2 pattern=$3
if [[ ! -f $dir/CMakeCache.txt ]]; then
  echo "expect_build_failure: no mcu build tree at $dir; run: cmake --workflow --preset mcu" >&2
  exit 1
fi
output=$(cmake --build "$dir" --target "$target" 2>&1)
status=$?
printf '%s\n' "$output" | tail -5
if [[ $status -eq 0 ]]; then
  echo "expect_build_failure: $target built, but must not" >&2
  exit 1
fi
grep -Eq -- "$pattern" <<<"$output" || { echo "expect_build_failure: failed, but not with: $pattern" >&2; exit 1; }
echo "expect_build_failure: $target refused as expected"
