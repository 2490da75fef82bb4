#!/bin/bash
# Inside the vcan sandbox: arkin-arm + arkin can-stream on vcan0, watched by candump; python-can checks the logs.
# usage: can_end_to_end.sh ARKIN ARKIN_ARM WORKDIR
set -u
arkin=$1 arm=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
observer="/usr/bin/python3 $here/can_observer.py"
. "$here/candump_drain.sh"
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT

# A trajectory as `arkin simulate` writes it: t, q1..q6, then qd1..qd6 (ignored by can-stream).
/usr/bin/python3 - > traj.csv <<'PY'
import math
print("t," + ",".join("q%d" % j for j in range(1, 7)) + "," + ",".join("qd%d" % j for j in range(1, 7)))
for i in range(201):
    t = i * 0.01
    q = [0.4 * math.sin(0.9 * t + 0.5 * j) * (1 - math.cos(math.pi * t / 2.0)) / 2 for j in range(6)]
    print("%.3f," % t + ",".join("%.6f" % v for v in q) + "," + ",".join("0" for _ in q))
PY

stdbuf -oL candump -r 8000000 -L vcan0 > candump.log & pids+=($!)
"$arm" --can vcan0 --nodes 1-6 --log arm.log > arm.out 2>&1 & arm_pid=$!; pids+=($arm_pid)
sleep 1
"$arkin" can-stream --heartbeat-timeout-ms 1000 --lost-tpdo-limit 100 --can vcan0 --nodes 1-6 --trajectory traj.csv --period-us 10000 --report report.json --verbose
rc=$?
sleep 0.3
kill "$arm_pid"; wait "$arm_pid" 2>/dev/null
drain_candump candump.log || exit 1
cleanup; pids=()
echo "--- arkin-arm output (last lines)"; tail -n 3 arm.out
[ $rc -eq 0 ] || { echo "FAIL: can-stream exited $rc"; exit 1; }
grep -q "arkin-arm: in [0-9]* out [0-9]* send-failures 0" arm.out || { echo "FAIL: arkin-arm printed no status line"; exit 1; }
# python-can reads candump's log and the arm's own log (a live python-can capture cannot keep up inside UML).
$observer check-e2e candump.log candump.log arm.log traj.csv report.json
