#!/usr/bin/env bash
# ntrfc-6dof refuses bad input with one line on stderr, exit status 2, and writes no output file.
set -u
bin=$1
scenarios=$2
. "$(dirname "${BASH_SOURCE[0]}")/../support/expect_refusal.sh"

expect_refusal "positive K_F" "ntrfc.K_F_lin_in_per_lbf_s: element 2 must be <= 0" \
  run "$scenarios/6dof_corner.toml" "--ntrfc.K_F_lin_in_per_lbf_s=[-0.0083,-0.0083,0.01]"
expect_refusal "NaN" "tool.spring_N_per_m: must be finite" run "$scenarios/6dof_corner.toml" --tool.spring_N_per_m=nan
expect_refusal "unknown field" "servo.gain: unknown field" run "$scenarios/6dof_corner.toml" --servo.gain=1
expect_refusal "missing file" "nope.toml" run "$work/nope.toml"
printf '[plant]\nm = 1\n' >"$work/other.toml"
expect_refusal "a 1P file" "$work/other.toml: plant: unknown section" run "$work/other.toml"
printf '[run]\nduration = "long"\n' >"$work/typed.toml"
expect_refusal "wrong type" "$work/typed.toml: run.duration: must be a number" run "$work/typed.toml"
expect_refusal "hole past the board" "environment.hole_index: 5 is past the last hole" \
  run "$scenarios/6dof_peg_hole.toml" --environment.hole_index=5

expect_refusal "unknown option" "--verbose: unknown option" run "$scenarios/6dof_z.toml" --verbose=1

# And a good run writes its file, and --json prints one valid JSON object, whatever the path holds.
odd="$work/a \"quoted\" \\ dir"
mkdir -p "$odd"
cp "$scenarios/6dof_z.toml" "$odd/z.toml"
for path in "$scenarios/6dof_z.toml" "$odd/z.toml"; do
  if "$bin" run "$path" --run.duration=2 --json --csv "$work/good.csv" >"$work/json" && [[ -s $work/good.csv ]] &&
     [[ $(wc -l <"$work/json") -eq 1 ]] &&
     /usr/bin/python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); assert d["ok"] is True and d["scenario"] == sys.argv[2]' "$work/json" "$path"; then
    passed=$((passed + 1))
  else
    echo "FAIL good run output ($path)"; cat "$work/json"; fail=$((fail + 1))
  fi
done

echo "$passed passed, $fail failed"
[[ $fail -eq 0 ]]
