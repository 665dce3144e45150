#!/usr/bin/env bash
# ntrfc-1p refuses bad input with one line on stderr, exit status 2, and writes no output file.
set -u
bin=$1
scenarios=$2
# "sanitized": the sanitizer build leaves out the paper command's JSON check (its sweeps take a
# minute under ASan; the same writer is checked by run and tune, and the whole by the plain build).
sanitized=${3:-}
. "$(dirname "${BASH_SOURCE[0]}")/../support/expect_refusal.sh"

expect_refusal "positive k_F" "fma.k_F = 0.01: unstable in contact: Routh-Hurwitz needs a0 = -kP k_E k_F > 0" \
  run "$scenarios/1p_paper.toml" --fma.k_F=0.01
expect_refusal "m = 0" "plant.m: must be > 0" run "$scenarios/1p_paper.toml" --plant.m=0
expect_refusal "NaN" "environment.k_E: must be finite" run "$scenarios/1p_paper.toml" --environment.k_E=nan
expect_refusal "unknown field" "fma.gain: unknown field" run "$scenarios/1p_paper.toml" --fma.gain=1
expect_refusal "missing file" "nope.toml" run "$work/nope.toml"
printf '[plant]\nm = 1\n' >"$work/short.toml"
expect_refusal "missing field" "$work/short.toml: plant.c_A: missing" run "$work/short.toml"
expect_refusal "tune bad range" "--kF-from, --kF-to" tune "$scenarios/1p_paper.toml" --kF-from=-0.01 --kF-to=-0.1
expect_refusal "tune positive k_F" "fma.k_F = 0.5" tune "$scenarios/1p_paper.toml" --fma.k_F=0.5

expect_refusal "unknown option" "--frobnicate: unknown option" run "$scenarios/1p_paper.toml" --frobnicate=1
expect_refusal "no value" "--plant.m: expected --section.field=value" run "$scenarios/1p_paper.toml" --plant.m

# And a good run does write its file, and --json prints one valid JSON object, whatever the
# scenario's path holds (a quote, a double quote, a backslash, a newline).
odd="$work/it's \"odd\" \\ dir"$'\n'"x"
mkdir -p "$odd"
cp "$scenarios/1p_paper.toml" "$odd/s.toml"
json_ok() {  # file [expected scenario path]
  /usr/bin/python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
if len(sys.argv) > 2:
    assert abs(d["f_Mss_N"] + 4.4444) < 1e-3 and d["scenario"] == sys.argv[2]
' "$@"
}
for path in "$scenarios/1p_paper.toml" "$odd/s.toml"; do
  if "$bin" run "$path" --json --csv "$work/good.csv" >"$work/json" && [[ -s $work/good.csv ]] &&
     [[ $(wc -l <"$work/json") -eq 1 ]] && json_ok "$work/json" "$path"; then
    passed=$((passed + 1))
  else
    echo "FAIL good run output ($path)"; cat "$work/json"; fail=$((fail + 1))
  fi
done
if "$bin" tune "$odd/s.toml" --count=4 --refine=0 --duration=3 --json >"$work/json" && json_ok "$work/json"; then
  passed=$((passed + 1))
else
  echo "FAIL tune --json: not one JSON object"; head -c 300 "$work/json"; fail=$((fail + 1))
fi
if [[ $sanitized == sanitized ]]; then
  echo "paper --json: checked in the plain build"
elif "$bin" paper --scenarios "$scenarios" --out "$work/paper" --json >"$work/json" && json_ok "$work/json"; then
  passed=$((passed + 1))
else
  echo "FAIL paper --json: not one JSON object"; head -c 300 "$work/json"; fail=$((fail + 1))
fi

echo "$passed passed, $fail failed"
[[ $fail -eq 0 ]]
