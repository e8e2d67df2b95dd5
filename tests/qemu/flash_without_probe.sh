#!/usr/bin/env bash
# tools/flash: --help exits 0 and lists the exit codes, an unknown flag exits 2
# with a usage line, and with no probe (an adapter serial no probe has) each
# flashing program fails within its timeout with exit 4 and a message naming
# the missing probe; a program not installed fails with exit 3 instead.
#   flash_without_probe.sh ROOT
set -uo pipefail
flash=$1/tools/flash
status=0
check() {  # check WANT_STATUS REGEX COMMAND...
  local want=$1 regex=$2 out rc
  shift 2
  out=$(timeout 60 "$@" 2>&1)
  rc=$?
  if [[ $rc -ne $want ]] || ! grep -qE "$regex" <<< "$out"; then
    printf 'FAIL %s: exit %s (want %s), output:\n%s\n' "$*" "$rc" "$want" "$out" >&2
    status=1
  else
    echo "ok: $* -> exit $rc"
  fi
}
check 0 "^Exit codes: 0 written and verified" "$flash" --help
check 2 "^usage: tools/flash .*IMAGE" "$flash" --bogus image.elf
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '\0\0\0\x20' > "$tmp/probe-test.bin"
for tool in openocd st-flash; do
  if command -v "$tool" > /dev/null; then
    check 4 "no debug probe found with serial HILNOPROBE0" \
      "$flash" --tool "$tool" --serial HILNOPROBE0 --timeout 30 "$tmp/probe-test.bin"
  else
    check 3 "$tool is not installed" "$flash" --tool "$tool" "$tmp/probe-test.bin"
  fi
done
exit $status
