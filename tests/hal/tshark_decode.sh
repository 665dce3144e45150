#!/usr/bin/env bash
# A bring-up capture written by the project's pcap writer, decoded by Wireshark's CANopen
# dissector: the expected services, in the expected order.
set -u
writer=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v tshark >/dev/null || { echo "FAIL: tshark not installed (tools/setup installs it)"; echo "0 passed, 1 failed"; exit 1; }
"$writer" "$work/bringup.pcap" || { echo "FAIL: writer"; echo "0 passed, 1 failed"; exit 1; }
tshark -r "$work/bringup.pcap" -d can.subdissector,canopen -T fields -e _ws.col.Info 2>/dev/null >"$work/got"
cat >"$work/want" <<'WANT'
NMT: Reset communication [0x2]
NMT Error Control: Boot-up [0x2]
Default-SDO (rx): Initiate download request
Default-SDO (tx): Initiate download response
Default-SDO (rx): Initiate download request
Default-SDO (tx): Initiate download response
NMT: Start remote node [0x2]
NMT Error Control: Operational [0x2]
SYNC
PDO1 (rx)
PDO1 (tx)
SYNC
PDO1 (rx)
PDO1 (tx)
SYNC
PDO1 (rx)
PDO1 (tx)
WANT
if diff -u "$work/want" "$work/got"; then
  echo "1 passed, 0 failed"
else
  echo "0 passed, 1 failed"
  exit 1
fi
