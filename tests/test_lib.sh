# Helpers shared by the shell test scripts (cli_test.sh, reliability_test.sh, sweep_test.sh, ...).
# Source it after setting case_name.

# scratch_dir: $work, a fresh directory removed when the script exits; enter_scratch: the same,
# and cd into it (every script's prologue, once)
scratch_dir() {
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
}
enter_scratch() {
  scratch_dir
  cd "$work" || exit 1
}

fail() { echo "FAIL [$case_name]: $*" >&2; exit 1; }

# expect CODE PATTERN CMD...: runs CMD, requires the exit code and PATTERN in its output;
# the output is left in $last_out
expect() {
  local code="$1" pattern="$2"
  shift 2
  local out rc
  out="$("$@" 2>&1)"
  rc=$?
  [ "$rc" -eq "$code" ] || fail "exit $rc, expected $code: $* -> $out"
  # a here-string, not a pipe: under pipefail, grep -q leaving early would SIGPIPE the echo
  grep -qE -- "$pattern" <<< "$out" || fail "output lacks /$pattern/: $* -> $out"
  last_out="$out"
}
