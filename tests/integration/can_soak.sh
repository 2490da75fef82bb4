#!/bin/bash
# Inside the vcan sandbox: 10000 SYNC cycles x 6 nodes at 1 ms; zero lost / out-of-order, zero ENOBUFS.
# Observers: the master's own counters (every TPDO arrived), and the receiving end: arkin-arm counts every
# SYNC (and gaps in the SYNC counter) and RPDO per node. candump is not used here: under user-mode-linux it
# cannot keep up with ~7000 frames/s written to the host filesystem and drops frames in its own socket.
# usage: can_soak.sh ARKIN ARKIN_ARM WORKDIR [CYCLES]
set -u
arkin=$1 arm=$2 work=$3 cycles=${4:-10000}
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
"$arm" --can vcan0 --nodes 1-6 > arm.out 2>&1 & arm_pid=$!
trap 'kill $arm_pid 2>/dev/null' EXIT
sleep 0.7
# --heartbeat-timeout-ms 1000, --lost-tpdo-limit 1000 (1 s): a loaded host starves the guest for longer than the
# defaults; the soak counts frames, the watchdogs are tested elsewhere.
"$arkin" can-stream --heartbeat-timeout-ms 1000 --lost-tpdo-limit 1000 --can vcan0 --nodes 1-6 --hold --cycles "$cycles" --period-us 1000 --report soak.json
rc=$?
sleep 0.3
kill $arm_pid; wait $arm_pid 2>/dev/null
[ $rc -eq 0 ] || { echo "FAIL: can-stream exited $rc"; exit 1; }
/usr/bin/python3 "$here/can_observer.py" report soak.json cycles == "$cycles" sync_sent == "$cycles" tpdo_lost == 0 \
  enobufs == 0 eagain == 0 send_failures == 0 malformed == 0 unexpected == 0 || exit 1
final=$(grep '^arkin-arm: in' arm.out | tail -n 1)
echo "$final" | grep -q 'send-failures 0' || { echo "FAIL: the arm could not send everything"; exit 1; }
echo "$final"
for n in 1 2 3 4 5 6; do
  # After the safe end: disabled (0x0006 shutdown), NMT pre-operational, and no EMCY ever.
  echo "$final" | grep -q "| $n pre-operational ready-to-switch-on pos [-0-9]* syncs $cycles gaps 0 rpdos $cycles emcy 0" \
    || { echo "FAIL: node $n did not see exactly $cycles SYNC and RPDO without gaps"; exit 1; }
done
echo "soak ok: $cycles SYNC x 6 nodes: no SYNC/RPDO lost or out of order at the drives, no TPDO lost at the master"
