#!/usr/bin/env bash
# ntrfc-board and ntrfc-sim on bad input: one line naming the file, the field and the reason,
# exit status 2, and no log file written. A CAN interface that cannot be opened: one line, exit 1.
#   board_bad_input.sh NTRFC_BOARD NTRFC_SIM CONFIG SCENARIO
set -uo pipefail
board=$1 sim=$2 config=$3 scenario=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fails=0
expect() {  # expect STATUS PATTERN -- COMMAND...
  local want=$1 pattern=$2
  shift 3
  "$@" >"$work/out" 2>"$work/err"
  local got=$?
  local n
  n=$(wc -l <"$work/err")
  if [[ $got -ne $want || $n -ne 1 ]] || ! grep -q -- "$pattern" "$work/err" || [[ -e "$work/bus.log" ]]; then
    echo "FAIL: $* -> status $got (want $want), $n stderr lines:"; cat "$work/err"; fails=$((fails + 1))
  else
    echo "PASS: $(cat "$work/err")"
  fi
}
expect 2 "command line (--ntrfc.k_F): ntrfc.k_F: must be in \[-1000, 0\] (got 0.5)" -- "$board" "$config" --ntrfc.k_F=0.5 --log.candump="$work/bus.log"
expect 2 "command line (--joint\[0\].node): joint\[0\].node: must be in \[1, 127\] (got 200)" -- "$board" "$config" --joint[0].node=200 --log.candump="$work/bus.log"
expect 2 "command line (--board.rt_priority): board.rt_priority: must be an integer" -- "$board" "$config" --board.rt_priority=high --log.candump="$work/bus.log"
expect 2 "$work/missing.toml: cannot read the file: No such file" -- "$board" "$work/missing.toml"
expect 2 "ntrfc-board: a board config is needed (ntrfc-board --help for usage)" -- "$board"
expect 2 "ntrfc-board: --verbose: unknown option" -- "$board" "$config" --verbose
expect 2 "ntrfc-sim: --idle-timeout: must be a number of seconds > 0 (got -1)" -- "$sim" --board "$config" --scenario "$scenario" --idle-timeout -1
expect 2 "ntrfc-sim: $config: " -- "$sim" --board "$config" --scenario "$config"
expect 1 "servo amplifiers on can0 socket: nocan7: " -- "$board" "$config" --bus[0].interface=nocan7 --log.candump="$work/bus.log"
exit $((fails > 0))
