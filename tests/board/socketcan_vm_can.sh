#!/usr/bin/env bash
# SocketCAN on real kernel CAN drivers: qemu's emulated Kvaser PCIcan controllers (SJA1000, the
# guest kernel's sja1000 + kvaser_pci drivers) on two qemu CAN buses (tools/vm/run --can-buses 2:
# canbus0 = can0 + can1, canbus1 = can2 + can3). Checks, in the VM:
#   - the interface mapping lines NTRFC-VM-CAN (which canX pairs share a qemu bus);
#   - per bus, both directions: 606 frames (cangen: standard and extended, DLC 0..8, changing data;
#     cansend: the identifier edges, remote frames of DLC 0) sent on one controller arrive on the
#     other intact and in order (candump on both controllers records the same sequence), and the
#     other bus's controllers see none of them;
#   - per controller: `ip -d -s link` says ERROR-ACTIVE, berr-counter tx 0 rx 0, bitrate 1000000,
#     and the TX/RX packet counters moved by exactly the frames sent and received, no RX errors;
#   - socketcan_vm_probe on can0 (isolation partner can2) and on can2 (partner can0): the
#     SocketCanBus checks through the real driver (echo after TX-complete, 10-frame TX queue).
# The probes come last: their remote frames with DLC > 0 put qemu 7.2's SJA1000 receive FIFO out
# of step on the peer controller (it then counts every frame as an overrun; docs/vm-test.md), so
# only INFO lines follow them.
#   socketcan_vm_can.sh ROOT SOCKETCAN_VM_PROBE
set -euo pipefail
root=$1 probe=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat >"$work/guest.sh" <<'GUEST'
IP=/usr/sbin/ip  # iproute2 (busybox sh would run its own ip applet for a bare `ip`)
failed=0
check() {  # check STATUS WHAT
  if [ "$1" -eq 0 ]; then echo "PASS $2"; else echo "FAIL $2"; failed=1; fi
}
stat() { cat /sys/class/net/$1/statistics/$2; }
frames() { cut -d' ' -f3 "$1"; }  # candump -L: "(time) iface frame"

# bus A B OTHER1 OTHER2: traffic both ways between A and B; OTHER1, OTHER2 must see none of it.
bus() {
  a=$1 b=$2 o1=$3 o2=$4
  for i in $a $b; do
    eval "tx0_$i=$(stat $i tx_packets) rx0_$i=$(stat $i rx_packets) err0_$i=$(stat $i rx_errors)"
  done
  for i in $a $b $o1 $o2; do candump -L -T 2500 $i >/tmp/cap.$i & done
  sleep 0.5
  for s in $a $b; do
    cangen $s -n 300 -g 0 -p 100 -I i -L i -D i
    cangen $s -n 300 -g 0 -p 100 -e -I i -L i -D i
    for f in 000# 7FF#0011223344556677 00000000#AA 1FFFFFFF#0102030405060708 123#R 1ABCDE00#R; do
      cansend $s $f
    done
  done
  wait
  n_a=$(wc -l </tmp/cap.$a) n_b=$(wc -l </tmp/cap.$b)
  frames /tmp/cap.$a >/tmp/f.$a
  frames /tmp/cap.$b >/tmp/f.$b
  cmp -s /tmp/f.$a /tmp/f.$b; same=$?
  [ "$n_a" -eq 1212 ] && [ "$n_b" -eq 1212 ] && [ $same -eq 0 ]
  check $? "$a <-> $b: 2 x 606 frames (standard, extended, DLC 0..8, RTR DLC 0) recorded alike on both ($n_a and $n_b lines, same order: $([ $same -eq 0 ] && echo yes || echo no))"
  [ "$(grep -c '#R' /tmp/f.$b)" -eq 4 ] && grep -q '^1FFFFFFF#0102030405060708$' /tmp/f.$b && grep -q '^000#$' /tmp/f.$b
  check $? "$a <-> $b: the edges (000#, 1FFFFFFF#0102030405060708, remote frames) among them"
  iso=$(cat /tmp/cap.$o1 /tmp/cap.$o2 | wc -l)
  [ "$iso" -eq 0 ]
  check $? "isolation: $o1 and $o2 (the other qemu bus) received none of them ($iso frames)"
  for i in $a $b; do
    eval "tx0=\$tx0_$i rx0=\$rx0_$i err0=\$err0_$i"
    dtx=$(($(stat $i tx_packets) - tx0)) drx=$(($(stat $i rx_packets) - rx0)) derr=$(($(stat $i rx_errors) - err0))
    [ $dtx -eq 606 ] && [ $drx -eq 606 ] && [ $derr -eq 0 ]
    check $? "$i: counters moved by the frames: TX +$dtx, RX +$drx (want 606 each), RX errors +$derr"
    $IP -d -s link show $i >/tmp/ip.$i
    grep -q 'can state ERROR-ACTIVE (berr-counter tx 0 rx 0)' /tmp/ip.$i && grep -q 'bitrate 1000000 ' /tmp/ip.$i
    check $? "$i: ip -d -s link: ERROR-ACTIVE, berr-counter tx 0 rx 0, bitrate 1000000"
  done
  echo "--- ip -d -s link show $a"
  cat /tmp/ip.$a
}

bus can0 can1 can2 can3
bus can2 can3 can0 can1

for pair in "can0 can2" "can2 can0"; do
  ./socketcan_vm_probe $pair >/tmp/probe.out; rc=$?
  grep -E '^(FAIL|INFO)' /tmp/probe.out
  check $rc "socketcan_vm_probe $pair: $(tail -n 1 /tmp/probe.out)"
done
for i in can0 can1 can2 can3; do
  echo "INFO $i after the probes: $($IP -d link show $i | sed -n 's/.*can state \([^ ]*\).*/\1/p'), TX $(stat $i tx_packets), RX $(stat $i rx_packets), RX overruns $(stat $i rx_over_errors)"
done
exit $failed
GUEST
set +e
"$root/tools/vm/run" --timeout 150 --can-buses 2 --file "$probe" --file "$work/guest.sh" -- sh guest.sh | tee "$work/out"
rc=${PIPESTATUS[0]}
set -e
map=0
for want in "NTRFC-VM-CAN canbus0: can0 can1" "NTRFC-VM-CAN canbus1: can2 can3"; do
  if grep -qx "$want" "$work/out"; then echo "PASS mapping: $want"; else echo "FAIL mapping: no line '$want'"; map=1; fi
done
if [[ $rc -ne 0 ]]; then echo "socketcan_vm_can: the VM run failed (exit status $rc)"; exit 1; fi
exit $map
