#!/usr/bin/env bash
# The R5 plant core's capture of a run under QEMU (board/zynqmp-r5: r5_1p_paper and r5_arm_corner
# write them), decoded by Wireshark's CANopen dissector: each drive's bring-up as the Linux board
# does it (one NMT reset communication for all, the boot-up of each node, five identity reads and
# the 0x6061 read-back, the device name's four segments, the configuration writes, one NMT start),
# every period one SYNC with an RPDO1 and a TPDO1 from each drive, each drive's heartbeats at the
# configured 50 ms, the NMT stop at the end (sent more than once), and the sensor's and the
# station's frames beside them.
#   tshark_r5.sh CAPTURE NODES MIN_SYNCS STATION_DIVISOR DOWNLOADS
# NODES: drives 1..NODES; STATION_DIVISOR: SYNCs per station command; DOWNLOADS: the SDO writes of
# the whole bring-up (18 a drive, and the config's extra sdo_writes).
set -u
[[ $# -eq 5 ]] || { echo "usage: tshark_r5.sh CAPTURE NODES MIN_SYNCS STATION_DIVISOR DOWNLOADS"; exit 2; }
capture=$1
nodes=$2
min_syncs=$3
station_divisor=$4
downloads=$5
command -v tshark >/dev/null || { echo "FAIL: tshark not installed (tools/setup installs it)"; exit 1; }
[[ -s $capture ]] || { echo "FAIL: no capture at $capture"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
tshark -r "$capture" -d can.subdissector,canopen -T fields -e _ws.col.Info 2>/dev/null >"$work/info.txt"
tshark -r "$capture" -T fields -e frame.time_relative -e can.id 2>/dev/null >"$work/ids.txt"
fails=0
check() {  # check WHAT GOT WANT
  if [[ "$2" == "$3" ]]; then echo "PASS $1: $2"; else echo "FAIL $1: got $2, want $3"; fails=$((fails + 1)); fi
}
at_least() {  # at_least WHAT GOT MIN
  if [[ "$2" -ge "$3" ]]; then echo "PASS $1: $2 (>= $3)"; else echo "FAIL $1: got $2, want >= $3"; fails=$((fails + 1)); fi
}
count() { grep -c -- "$1" "$work/info.txt"; }
id_count() { awk -v id="$1" '$2 == id' "$work/ids.txt" | wc -l; }
check "NMT reset communication" "$(count 'NMT: Reset communication')" 1
want_bootups=$(for n in $(seq 1 "$nodes"); do printf 'Boot-up [0x%x] ' "$n"; done)
check "boot-ups" "$(grep -o 'Boot-up \[0x[0-9a-f]*\]' "$work/info.txt" | sort -uV | tr '\n' ' ')" "$want_bootups"
check "SDO upload requests (5 reads and the 0x6061 read-back a drive)" "$(count 'Initiate upload request')" $((6 * nodes))
check "SDO upload segments (the 28-byte name, each drive)" "$(count 'Upload segment request')" $((4 * nodes))
check "SDO download requests" "$(count 'Initiate download request')" "$downloads"
check "SDO download responses" "$(count 'Initiate download response')" "$downloads"
check "NMT start" "$(count 'NMT: Start remote node')" 1
syncs=$(count '^SYNC$')
at_least "SYNCs" "$syncs" "$min_syncs"
check "RPDO1s (one a drive a SYNC)" "$(count 'PDO1 (rx)')" $((nodes * syncs))
check "TPDO1s (one a drive a SYNC)" "$(count 'PDO1 (tx)')" $((nodes * syncs))
at_least "NMT stops (repeated)" "$(count 'Stop remote node')" 2
# Each drive's heartbeats (0x700 + node) at 50 ms over the run: about 20 a second of capture.
span=$(awk 'END { printf "%d", $1 }' "$work/ids.txt")
for n in $(seq 1 "$nodes"); do
  hb=$(id_count $((0x700 + n)))
  if [[ $hb -ge $((span * 20 - 20)) && $hb -le $((span * 20 + 20)) ]]; then echo "PASS heartbeats of node $n: $hb in ${span} s"
  else echo "FAIL heartbeats of node $n: $hb in ${span} s (want 20 a second)"; fails=$((fails + 1)); fi
done
# The F/T sensor (0x010 request and first reply, 0x011 second) and the master link (0x300, 0x301
# every STATION_DIVISOR periods, 0x302 reflection every period).
at_least "F/T READ_SG replies (0x011)" "$(id_count 17)" "$min_syncs"
at_least "station rate commands (0x300)" "$(id_count 768)" $((min_syncs / station_divisor))
at_least "force reflections (0x302)" "$(id_count 770)" "$min_syncs"
exit $((fails > 0))
