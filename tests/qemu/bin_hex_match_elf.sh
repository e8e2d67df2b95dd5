#!/usr/bin/env bash
# Every image of an mcu build tree has NAME.bin and NAME.hex beside NAME.elf
# holding exactly the .elf's flash contents: objcopy writes them again from
# the .elf and cmp compares; the .bin's size is the flash the .elf programs.
#   bin_hex_match_elf.sh OBJCOPY BUILD_DIR
set -uo pipefail
objcopy=$1
dir=$2/firmware/platform/stm32/images
mapfile -t images < <(find "$dir" -maxdepth 1 -name '*.elf' ! -name '*heap-probe*' | sort)
if [[ ${#images[@]} -eq 0 ]]; then
  echo "bin_hex_match_elf: no images in $dir; build with: cmake --build --preset mcu" >&2
  exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
status=0
for elf in "${images[@]}"; do
  stem=${elf%.elf}
  name=$(basename "$stem")
  for kind in bin hex; do
    if [[ ! -s $stem.$kind ]]; then
      echo "FAIL $name: no $name.$kind beside the .elf" >&2; status=1; continue
    fi
    format=binary; [[ $kind == hex ]] && format=ihex
    "$objcopy" -O "$format" "$elf" "$tmp/$name.$kind"
    cmp "$tmp/$name.$kind" "$stem.$kind" || { echo "FAIL $name.$kind differs from its .elf" >&2; status=1; }
  done
  # Flash programmed by the .elf: code and constants (text) plus .data's image.
  flash=$(arm-none-eabi-size "$elf" | awk 'NR == 2 { print $1 + $2 }')
  bin_size=$(stat -c %s "$stem.bin")
  # Sections are 4-byte aligned: the .bin may hold alignment padding between them.
  if (( bin_size < flash || bin_size > flash + 64 )); then
    echo "FAIL $name.bin is $bin_size bytes, the .elf programs $flash" >&2; status=1
  fi
  echo "$name: .bin $bin_size bytes (flash $flash), .hex $(stat -c %s "$stem.hex") bytes: match"
done
exit $status
