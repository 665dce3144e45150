# Shared by the command-line bad-input tests: source it, then call expect_refusal. Sets work,
# passed, fail; expects $bin.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
passed=0

expect_refusal() {  # description, expected stderr substring, args... (--csv FILE is appended)
  local what=$1 expect=$2
  shift 2
  local out=$work/out.csv
  rm -f "$out"
  "$bin" "$@" --csv "$out" >"$work/stdout" 2>"$work/stderr"
  local rc=$?
  local lines
  lines=$(wc -l <"$work/stderr")
  if [[ $rc -ne 2 ]]; then echo "FAIL $what: exit $rc, expected 2"; fail=$((fail + 1)); return; fi
  if [[ $lines -ne 1 ]]; then echo "FAIL $what: $lines lines on stderr"; cat "$work/stderr"; fail=$((fail + 1)); return; fi
  if ! grep -qF -- "$expect" "$work/stderr"; then echo "FAIL $what: got: $(cat "$work/stderr")"; fail=$((fail + 1)); return; fi
  if [[ -e $out || -e $out.tmp || -s $work/stdout ]]; then echo "FAIL $what: output written"; fail=$((fail + 1)); return; fi
  passed=$((passed + 1))
}
