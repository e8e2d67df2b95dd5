#!/usr/bin/env bash
# Configures a fresh mcu tree of SOURCE_DIR whose HIL_HOST_BUILD_DIR holds no
# hil-scenario-header and passes only when configuring stops with the message
# that names the missing tool and the cache variable to set.
#   expect_configure_failure.sh SOURCE_DIR
set -uo pipefail
src=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
output=$(cmake -S "$src" -B "$work/mcu" -G Ninja --toolchain "$src/toolchain/arm-none-eabi.cmake" \
  -DHIL_HOST_BUILD_DIR="$work/no-host" 2>&1)
status=$?
if [[ $status -eq 0 ]]; then
  echo "expect_configure_failure: the mcu tree configured without a host tool" >&2
  exit 1
fi
for pattern in "$work/no-host/bin/hil-scenario-header not found" "HIL_HOST_BUILD_DIR"; do
  tr -s ' \n' ' ' <<<"$output" | grep -Fq -- "$pattern" || {
    printf '%s\n' "$output" | tail -12
    echo "expect_configure_failure: failed, but not with: $pattern" >&2
    exit 1
  }
done
echo "expect_configure_failure: configuring stopped with the tool and HIL_HOST_BUILD_DIR named"
