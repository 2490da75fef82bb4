#!/bin/bash
# Inside the vcan sandbox: fault handling of arkin can-stream against arkin-arm on vcan0.
# usage: can_faults.sh ARKIN ARKIN_ARM WORKDIR
set -u
arkin=$1 arm=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
observer="/usr/bin/python3 $here/can_observer.py"
. "$here/candump_drain.sh"
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
pids=()  # long-running background processes (arm, candump); never a bare `wait`, they do not exit on their own
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; pids=(); }
trap cleanup EXIT
failures=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; failures=$((failures + 1)); fi; }
# Faults are injected once the stream runs (the first SYNC is on the bus), not after a fixed delay: a slow
# guest may still be bringing the drives up. The injector is one python-can process, listening before the
# stream starts, that sends everything right after the first SYNC (one cansend per frame could take seconds
# each in a starved guest, longer than the stream).
injector() {  # injector NAME FRAME...: background injector, returns once it listens on vcan0
  rm -f "$1.ready" "$1.done"
  $observer inject vcan0 "$1.ready" "$1.done" "${@:2}" > "$1.inject.out" 2>&1 & helper=$!
  for _ in $(seq 600); do [ -e "$1.ready" ] && return 0; sleep 0.1; done
  echo "injector $1 did not start: $(cat "$1.inject.out")"
}
# True when the log shows a SYNC after frame $2: the stream was still running when the faults arrived.
streamed_after() { awk -v id=" $2#" 'index($0, id) {g = NR} / 080#/ {s = NR} END {exit !(g && s > g)}' "$1"; }
start_arm() { "$arm" --can vcan0 --nodes 1-6 > "arm_$1.out" 2>&1 & arm_pid=$!; pids+=($arm_pid); sleep 0.7; }
# Sections 2-5 test other faults than a silent drive: there the heartbeat timeout is 5 s, so a guest that a
# loaded host starves for over a second (measured: a SAFE STOP "heartbeat lost" in the garbage stream, with two busy
# loops on the host) does not stop the stream they check. Section 1 keeps 1 s: it is the heartbeat test.
relaxed_heartbeat_ms=5000

# 1. Kill the arm mid-stream: heartbeat timeout -> quick stop, the node is reported, exit 3.
start_arm kill
# Killed once the drives are enabled and streaming (the arm's status line says so), not after a fixed
# delay: a slow guest may still be bringing the drives up after 2 s.
( for _ in $(seq 300); do grep -q operation-enabled arm_kill.out && break; sleep 0.1; done
  sleep 1; kill -9 $arm_pid ) & helper=$!
# --lost-tpdo-limit 1000: the heartbeat, not the missing TPDOs (which would find the arm in 5 SYNCs), is tested here.
"$arkin" can-stream --heartbeat-timeout-ms 1000 --lost-tpdo-limit 1000 --can vcan0 --nodes 1-6 --hold --cycles 20000 --period-us 2000 --report kill.json > kill.out 2>&1
rc=$?
cat kill.out | tail -n 4
check "killed arm -> exit 3" "[ $rc -eq 3 ]"
check "killed arm -> heartbeat lost reported with its node" "grep -q 'SAFE STOP: heartbeat lost, node [1-6]' kill.out"
# The arm dies about 1 s after its status line first shows it enabled, which a loaded guest prints late (3153
# cycles in one CI run at a mean period of 3.6 ms): 20000 cycles leave room for that and still tell a master that
# found the dead arm from one that streamed to the end.
check "killed arm -> stopped long before the 20000 cycles" "$observer report kill.json cycles '<' 15000 > /dev/null"
wait $helper

# 2. Documented recovery: restart the arm, run can-stream again (NMT reset + CiA 402 bring-up).
cleanup
start_arm recover
"$arkin" can-stream --heartbeat-timeout-ms "$relaxed_heartbeat_ms" --can vcan0 --nodes 1-6 --hold --cycles 300 --period-us 2000 --report recover.json > recover.out 2>&1
check "restart + new bring-up -> streams again" "[ $? -eq 0 ]"

# 3. Garbage frames on used and unused COB-IDs and an error frame: filters hold, errors counted, no stop.
stdbuf -oL candump -r 8000000 -L vcan0 > garbage.log & pids+=($!)
# 181: TPDO of node 1 with the wrong length; 703: heartbeat with no valid NMT state; 123, 7E5: unused;
# 601: an SDO request aimed at a drive (the drive answers; the master ignores the reply).
injector garbage 181#DEAD 703#55 123#112233 7E5#00 601#4000100000000000 error-frame
"$arkin" can-stream --heartbeat-timeout-ms "$relaxed_heartbeat_ms" --can vcan0 --nodes 1-6 --hold --cycles 1500 --period-us 2000 --report garbage.json > garbage.out 2>&1
rc=$?
wait $helper
tail -n 6 garbage.out
check "garbage injected while streaming" "[ -e garbage.done ] && drain_candump garbage.log && streamed_after garbage.log 7E5"
check "garbage -> stream completes (exit 0)" "[ $rc -eq 0 ]"
# sdo_stale == 1: the drive's SDO reply to a request the master did not make; 123 and 7E5 would each count as
# unexpected had the receive filter let them through.
check "garbage -> 2 malformed counted, unused ids filtered" \
  "$observer report garbage.json malformed == 2 unexpected == 0 sdo_stale == 1 tpdo_lost == 0"
check "error frame counted" "$observer report garbage.json error_frames '>=' 1"

# 4. An EMCY from a drive stops the stream.
injector emcy 083#1032010000000000
"$arkin" can-stream --heartbeat-timeout-ms "$relaxed_heartbeat_ms" --can vcan0 --nodes 1-6 --hold --cycles 1500 --period-us 2000 > emcy.out 2>&1
rc=$?
wait $helper
check "EMCY injected" "[ -e emcy.done ]"
check "EMCY -> exit 3" "[ $rc -eq 3 ]"
check "EMCY -> reported with node and code" "grep -q 'SAFE STOP: emergency (EMCY), node 3, code 0x3210' emcy.out"

# 5. A trajectory outside the joint limits never reaches the bus.
cleanup
start_arm limit
stdbuf -oL candump -r 8000000 -L vcan0 > limit.log & pids+=($!)
/usr/bin/python3 -c "
print('t,q1,q2,q3,q4,q5,q6')
for i in range(101): print('%.2f,%.3f,-9.0,0,0,0,0' % (i * 0.01, 10.0 * i / 100))" > far.csv
# Read as it is, the file is refused before any drive is brought up (the trajectory reader checks the limits) ...
"$arkin" can-stream --heartbeat-timeout-ms "$relaxed_heartbeat_ms" --can vcan0 --nodes 1-6 --trajectory far.csv --settle 1200 --period-us 2000 > refused.out 2>&1
refused_rc=$?
check "out-of-limit trajectory refused (exit 1, line and column named)" "[ $refused_rc -eq 1 ] && grep -q 'far.csv:[0-9]*: column 2 (q1): .* is outside the joint.s limits' refused.out"
# ... and with --clamp it streams, clamped by the reader; on the bus nothing passes the limit (the command gate, whose
# own clamping hal's command-gate tests cover, stands behind it).
"$arkin" can-stream --heartbeat-timeout-ms "$relaxed_heartbeat_ms" --can vcan0 --nodes 1-6 --trajectory far.csv --clamp --settle 1200 --period-us 2000 --report limit.json > limit.out 2>&1
rc=$?
drain_candump limit.log
cleanup
check "out-of-limit trajectory with --clamp -> streams, clamped (exit 0)" "[ $rc -eq 0 ] && grep -q 'far.csv: [0-9]* joint positions clamped into the limits (--clamp)' limit.out"
check "no RPDO beyond 2.9 rad (290000 + 5000 counts), no EMCY 0x8612" "$observer check-limit limit.log 295000"
check "joint 1 stands at its limit" "grep -q 'final positions (rad): 2.9' limit.out"

echo "fault checks failed: $failures"
[ $failures -eq 0 ]
