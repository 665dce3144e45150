#!/usr/bin/env bash
# ntrfc-1p refuses bad input with one line on stderr, exit status 2, and writes no output file.
set -u
bin=$1
scenarios=$2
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

# And a good run does write its file, and --json prints one JSON object.
"$bin" run "$scenarios/1p_paper.toml" --json --csv "$work/good.csv" >"$work/json" || { echo "FAIL good run"; fail=$((fail + 1)); }
if [[ -s $work/good.csv ]] && grep -q '"f_Mss_N": -4.444' "$work/json" && [[ $(wc -l <"$work/json") -eq 1 ]]; then
  passed=$((passed + 1))
else
  echo "FAIL good run output"; cat "$work/json"; fail=$((fail + 1))
fi

echo "$passed passed, $fail failed"
[[ $fail -eq 0 ]]
