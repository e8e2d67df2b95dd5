# tools/internal/cli.sh: the command-line conventions of the bash commands under tools/,
# sourced by them (not a command). Each command's header comment (line 2 up to the first
# line that is not a comment) is its help; one of its lines starts with "usage:".
#   cli_help SCRIPT          the header on stdout, without the "# "; the caller exits 0
#   cli_refuse SCRIPT WHY    "NAME: WHY" and the usage line on stderr, exit 2
#   cli_need SCRIPT N OPT    refuses OPT when it has no value (N: the caller's $#)

cli_help() {
  sed -n '2,/^[^#]/p' "$1" | sed '/^[^#]/d; s/^# \{0,1\}//'
}

cli_refuse() {
  local name usage
  name=$(basename "$1")
  usage=$(sed -n 's/^# *\(usage: .*\)/\1/p' "$1" | head -n 1)
  echo "$name: $2" >&2
  echo "${usage:-usage: tools/$name ...} (tools/$name --help: every option, exit codes)" >&2
  exit 2
}

cli_need() {
  [[ $2 -ge 2 ]] || cli_refuse "$1" "$3 needs a value"
}
