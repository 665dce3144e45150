#!/usr/bin/env bash
# The CANopen bring-up of one drive, as the master sequences it against the drive emulator,
# captured by the project's pcap writer and decoded by Wireshark's CANopen dissector: the
# expected services in the expected order.
set -u
writer=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v tshark >/dev/null || { echo "FAIL: tshark not installed (tools/setup installs it)"; echo "0 passed, 1 failed"; exit 1; }
"$writer" "$work/bringup.pcap" || { echo "FAIL: the bring-up did not reach operation enabled"; echo "0 passed, 1 failed"; exit 1; }
tshark -r "$work/bringup.pcap" -d can.subdissector,canopen -T fields -e _ws.col.Info 2>/dev/null >"$work/got"
lines=$(wc -l <"$work/got")
cycles=$(( (lines - 37) / 3 ))
{
  echo "NMT: Reset communication [All]"
  echo "NMT Error Control: Boot-up [0x2]"
  for _ in $(seq 17); do  # the 17 configuration writes, each confirmed
    echo "Default-SDO (rx): Initiate download request"
    echo "Default-SDO (tx): Initiate download response"
  done
  echo "NMT: Start remote node [All]"
  for _ in $(seq "$cycles"); do  # then every tick: RPDO1 (controlword, target), SYNC, TPDO1
    echo "PDO1 (rx)"
    echo "SYNC"
    echo "PDO1 (tx)"
  done
} >"$work/want"
if [[ $cycles -ge 4 ]] && diff -u "$work/want" "$work/got"; then
  echo "1 passed, 0 failed"
else
  echo "decoded $lines frames, $cycles cycles (need >= 4: Shutdown, Switch on, Enable operation, enabled)"
  echo "0 passed, 1 failed"
  exit 1
fi
