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
# Before the cycles: NMT reset, boot-up, 5 uploads and the device name's 4 segments (the emulator's
# 28-byte name, 7 bytes a segment), 18 writes and the read-back of 0x6061, NMT start: 59 frames.
cycles=$(( (lines - 59) / 3 ))
upload() { echo "Default-SDO (rx): Initiate upload request"; echo "Default-SDO (tx): Initiate upload response"; }
download() { echo "Default-SDO (rx): Initiate download request"; echo "Default-SDO (tx): Initiate download response"; }
{
  echo "NMT: Reset communication [All]"
  echo "NMT Error Control: Boot-up [0x2]"
  for _ in $(seq 5); do upload; done  # 0x1000, 0x1018 sub 1 and 2, 0x6502, 0x1008 (segmented)
  for _ in $(seq 4); do
    echo "Default-SDO (rx): Upload segment request"
    echo "Default-SDO (tx): Upload segment response"
  done
  download  # 0x1017 heartbeat producer
  download  # 0x6060 = 8
  upload    # 0x6061 read back
  for _ in $(seq 16); do download; done  # the other 16 configuration writes, each confirmed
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
