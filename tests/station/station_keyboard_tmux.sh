#!/usr/bin/env bash
# ntrfc-station's keyboard input under tmux (issue 16): the operator's keys in a real terminal,
# sent by tmux send-keys, against ntrfc-lab. 'c' resets the board, ten 'l' presses step vx to
# 0.1 m/s (the paper's rate: the contact force settles at xdot_C / K_F), the status line on the
# terminal shows the rate and the reflected force, 'x' presses the emergency stop (the board's
# supervisor stops), 'q' ends the station.
#
#   station_keyboard_tmux.sh NTRFC_LAB NTRFC_STATION SOURCE_DIR
set -euo pipefail
lab=$1 station=$2 src=$3
cfg=$src/board/merlin-linux/config/1p_desk.toml
link=(--master.key_file="$src/tests/data/master_test.key" --master.local_port=49411 --master.station_port=49412)
tmp=$(mktemp -d)
sock=ntrfc-kbd-$$
cleanup() { tmux -L "$sock" kill-server 2>/dev/null || true; rm -rf "$tmp"; }
trap cleanup EXIT
fail() { echo "FAIL $*"; echo "--- pane:"; cat "$tmp/pane" 2>/dev/null || true; kill "$lab_pid" 2>/dev/null; wait "$lab_pid" 2>/dev/null; echo "--- lab:"; cat "$tmp/lab.json" "$tmp/lab.err"; exit 1; }

"$lab" --board "$cfg" --scenario "$src/host-sim/scenarios/1p_paper.toml" --station=external --duration 6.5 --json --telemetry.address= "${link[@]}" > "$tmp/lab.json" 2> "$tmp/lab.err" &
lab_pid=$!
printf -v cmd '%q ' "$station" --board "$cfg" --input=keyboard --json "${link[@]}"
tmux -L "$sock" new-session -d -x 160 -y 8 "$cmd > $tmp/station.json; echo \$? > $tmp/rc; sleep 30"
sleep 0.5
tmux -L "$sock" send-keys c
sleep 0.2
for _ in 1 2 3 4 5 6 7 8 9 10; do tmux -L "$sock" send-keys l; done
sleep 4
tmux -L "$sock" capture-pane -p > "$tmp/pane"
grep -q 'v +0.100 +0.000 +0.000 m/s' "$tmp/pane" || fail "the status line does not show vx = 0.100 m/s"
# The reflected force on the status line: F about -4.4 N along x.
grep -Eq 'F +-4\.[34][0-9]{2} ' "$tmp/pane" || fail "the status line does not show the reflected -4.4 N"
tmux -L "$sock" send-keys x
sleep 0.3
tmux -L "$sock" capture-pane -p > "$tmp/pane"
grep -q 'E-STOP' "$tmp/pane" || fail "the status line does not show E-STOP"
tmux -L "$sock" send-keys q
for _ in $(seq 50); do [[ -s $tmp/rc ]] && break; sleep 0.1; done
[[ $(cat "$tmp/rc" 2>/dev/null) == 0 ]] || fail "ntrfc-station did not end with status 0 on 'q'"
wait "$lab_pid" || true
/usr/bin/python3 - "$tmp/lab.json" "$tmp/station.json" <<'PY'
import json, sys
r, s = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
print("lab:", r)
print("station:", s)
f, fx = r["F_M_mean_last_500"], r["F_expected"]
ok = [
    (f is not None and abs(f - fx) <= 0.01 * abs(fx), f"steady force {f} N within 1% of xdot_C/K_F {fx:.4f} N"),
    (abs(r["xdot_C"] - 0.1) < 1e-4, f"ten presses of 'l': xdot_C {r['xdot_C']} m/s"),
    # The board holds an e-stop until the station is heard: 'c' resets it when the station came up
    # after the bring-up (and is not needed when before), never refused.
    (r["resets"] <= 1 and r["resets_refused"] == 0 and r["running_ticks"] > 3000, f"the arm ran {r['running_ticks']} ticks"),
    (r["supervisor"] == "emergency stop", f"'x' stopped the arm: {r['supervisor']} ({r['supervisor_reason']})"),
    (s["input"] == "keyboard" and s["estops"] == 1 and s["resets"] == 1, "the station counted one e-stop and one reset"),
]
for good, what in ok:
    print(("ok   " if good else "FAIL ") + what)
sys.exit(0 if all(g for g, _ in ok) else 1)
PY
