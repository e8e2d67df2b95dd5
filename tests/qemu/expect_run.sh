#!/usr/bin/env bash
# Runs an image with tools/run-qemu and checks its exit status and output.
#   expect_run.sh STATUS IMAGE [RUN-QEMU OPTIONS/ARGS...] -- REGEX...
# Passes when the status is STATUS and every extended REGEX matches a line.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
expected_status=$1
shift
run_args=()
while [[ $# -gt 0 && $1 != "--" ]]; do run_args+=("$1"); shift; done
[[ $# -gt 0 ]] && shift

output=$("$here/../../tools/run-qemu" "${run_args[@]}" 2>&1)
status=$?
printf '%s\n' "$output"
if [[ $status -ne $expected_status ]]; then
  echo "expect_run: exit status $status, expected $expected_status" >&2
  exit 1
fi
for pattern in "$@"; do
  if ! grep -Eq -- "$pattern" <<<"$output"; then
    echo "expect_run: no line matches: $pattern" >&2
    exit 1
  fi
done
