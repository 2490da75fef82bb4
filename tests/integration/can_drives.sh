#!/bin/bash
# Inside the vcan sandbox: arkin can-stream against arkin-arm drives that behave as real ones do (--profile), one
# personality at a time and all of them on one bus, over real SocketCAN. Every run must bring up, stream and end
# with every drive disabled and NMT pre-operational, and the master's silence afterwards must raise no EMCY
# 0x8130; a mapping the master cannot use must fail clearly and leave nothing enabled; SIGTERM is a normal end;
# 20 normal ends in a row raise no EMCY 0x8130.
# usage: can_drives.sh ARKIN ARKIN_ARM WORKDIR [CASE]
#   CASE: one personality (slow-transitions, late-mode-display, fixed-mapping, no-bootup, minimal-od, lossy-tpdo),
#   fixed-mapping-other, mixed, minimal-od-eds, sigterm, repeat, or several of them comma-separated; absent: all.
set -u
arkin=$1 arm=$2 work=$3 only=${4:-}
wanted() { [ -z "$only" ] || [[ ",$only," == *",$1,"* ]]; }
here=$(cd "$(dirname "$0")" && pwd)
. "$here/candump_drain.sh"
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; pids=(); }
trap cleanup EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

stdbuf -oL candump -r 8000000 -L vcan0 > candump.log & pids+=($!)
# EMCY 0x8130 (heartbeat lost) from any drive: "(t) vcan0 08N#3081..."
heartbeat_emcys() { grep -cE " 0[89A-F][0-9A-F]#3081" "$1"; }
nodes_in() {  # nodes_in STATE LINE: drives the arm's status line shows in CiA 402 STATE
  echo "$2" | grep -o "| [0-9] [a-z-]* [a-z-]* pos" | grep -c " $1 pos"
}
# The arm's status after the master is gone: every drive out of operation enabled and NMT pre-operational.
check_left_safely() {  # check_left_safely NAME ARM_OUT
  local line
  line=$(grep '^arkin-arm: in' "$2" | tail -n 1)
  [ "$(nodes_in operation-enabled "$line")" -eq 0 ] || fail "$1: a drive is still operation enabled: $line"
  [ "$(echo "$line" | grep -o "| [0-9] operational " | wc -l)" -eq 0 ] || fail "$1: a drive is NMT operational: $line"
}

# run_case NAME EXPECTED_RC PROFILE_ARGS... -- CAN_STREAM_ARGS...
run_case() {
  local name=$1 expected=$2; shift 2
  local profile=() stream=()
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do profile+=("$1"); shift; done
  shift
  stream=("$@")
  "$arm" --can vcan0 --nodes 1-6 "${profile[@]}" > "arm_$name.out" 2>&1 & local arm_pid=$!
  sleep 0.7
  local mark
  mark=$(wc -l < candump.log)
  "$arkin" can-stream --can vcan0 --heartbeat-timeout-ms 1000 "${stream[@]}" --report "$name.json" > "$name.out" 2>&1
  local rc=$?
  sleep 2.5  # longer than the drives' master heartbeat timeout (2 x --heartbeat-timeout-ms = 2 s)
  kill "$arm_pid"; wait "$arm_pid" 2>/dev/null
  drain_candump candump.log || fail "$name: candump did not drain"
  tail -n +"$((mark + 1))" candump.log > "$name.log"
  [ "$rc" -eq "$expected" ] || { fail "$name: can-stream exited $rc, expected $expected"; tail -n 12 "$name.out"; }
  [ "$(heartbeat_emcys "$name.log")" -eq 0 ] || fail "$name: EMCY 0x8130 after the master ended"
  check_left_safely "$name" "arm_$name.out"
  echo "$name: exit $rc; $(grep -c '^safe end:' "$name.out") drives ended safely; $(grep -m1 -o 'node 1 in [0-9.]* ms' "$name.out")"
}

for p in slow-transitions late-mode-display fixed-mapping no-bootup minimal-od lossy-tpdo; do
  wanted "$p" && run_case "$p" 0 --profile "$p" -- --nodes 1-6 --hold --cycles 150
done
if wanted no-bootup; then
  grep -q "found by an SDO read of 0x1000" no-bootup.out || fail "no-bootup: the drives were not found by SDO"
fi
if wanted minimal-od; then
  grep -q "no heartbeat consumer (0x1016)" minimal-od.out || fail "minimal-od: the missing 0x1016 was not reported"
fi
if wanted lossy-tpdo; then
  /usr/bin/python3 "$here/can_observer.py" report lossy-tpdo.json tpdo_lost '>' 0 > /dev/null \
    || fail "lossy-tpdo: no lost TPDO counted"
fi

# A mapping the master cannot use: a clear error naming it, and nothing left enabled.
if wanted fixed-mapping-other; then
  run_case fixed-mapping-other 1 --profile 4=fixed-mapping-other -- --nodes 1-6 --hold --cycles 150
  grep -q "node 4: TPDO1 mapping 0x1A00 is fixed (read-only)" fixed-mapping-other.out \
    || fail "fixed-mapping-other: the error does not name the mapping"
fi

# Every personality at once on one bus.
if wanted mixed; then
  run_case mixed 0 --profile 1=slow-transitions --profile 2=late-mode-display --profile 3=fixed-mapping \
    --profile 4=no-bootup --profile 5=minimal-od --profile 6=lossy-tpdo,slow-transitions -- --nodes 1-6 --hold --cycles 300
fi

# The drives' EDS in a drives file: the master never asks a minimal drive for what it lacks, not one SDO abort.
if wanted minimal-od-eds; then
  "$arm" --eds minimal.eds --profile minimal-od > /dev/null || fail "arkin-arm --eds"
  { printf '[defaults]\ncounts_per_rad = 100000\neds = "minimal.eds"\n'
    for n in 1 2 3 4 5 6; do printf '[[drive]]\nnode = %d\n' $n; done; } > minimal_drives.toml
  run_case minimal-od-eds 0 --profile minimal-od -- --drives minimal_drives.toml --hold --cycles 150
  aborts=$(grep -cE " 5[89A-F][0-9A-F]#80" minimal-od-eds.log)
  [ "$aborts" -eq 0 ] || fail "minimal-od-eds: $aborts SDO aborts although the EDS says what the drives lack"
  echo "minimal-od with its EDS: $aborts SDO aborts"
fi

# SIGTERM mid-stream: quick stop, then the safe end, exit 0.
if wanted sigterm; then
  "$arm" --can vcan0 --nodes 1-6 > arm_sigterm.out 2>&1 & arm_pid=$!
  sleep 0.7
  "$arkin" can-stream --can vcan0 --nodes 1-6 --hold --cycles 100000 > sigterm.out 2>&1 & stream_pid=$!
  for _ in $(seq 300); do grep -q operation-enabled arm_sigterm.out && break; sleep 0.1; done
  sleep 0.5
  kill -TERM $stream_pid
  wait $stream_pid; rc=$?
  sleep 2.5
  kill $arm_pid; wait $arm_pid 2>/dev/null
  [ $rc -eq 0 ] || { fail "SIGTERM: exit $rc"; tail -n 8 sigterm.out; }
  grep -q "stopped on request" sigterm.out || fail "SIGTERM: no 'stopped on request'"
  check_left_safely sigterm arm_sigterm.out
  echo "SIGTERM: exit $rc, $(grep -c '^safe end:' sigterm.out) drives ended safely"
  grep -q "SAFE STOP" sigterm.out && { fail "SIGTERM: a safe stop before the signal"; grep "SAFE STOP" sigterm.out; }
fi

# 20 normal ends in a row against one arm: not one EMCY 0x8130.
if wanted repeat; then
  "$arm" --can vcan0 --nodes 1-6 > arm_repeat.out 2>&1 & arm_pid=$!
  sleep 0.7
  mark=$(wc -l < candump.log)
  ok=0
  for i in $(seq 20); do
    "$arkin" can-stream --can vcan0 --nodes 1-6 --hold --cycles 50 > "repeat_$i.out" 2>&1 && ok=$((ok + 1))
  done
  sleep 1.5
  kill $arm_pid; wait $arm_pid 2>/dev/null
  drain_candump candump.log || fail "repeat: candump did not drain"
  tail -n +"$((mark + 1))" candump.log > repeat.log
  [ $ok -eq 20 ] || { fail "repeat: $ok of 20 runs exited 0"; grep -h "SAFE STOP" repeat_*.out | head -3; }
  emcys=$(heartbeat_emcys repeat.log)
  [ "$emcys" -eq 0 ] || fail "repeat: $emcys EMCY 0x8130 over 20 runs"
  check_left_safely repeat arm_repeat.out
  echo "20 runs: $ok exited 0, $emcys EMCY 0x8130"
fi

[ $failures -eq 0 ] || { echo "can_drives${only:+ $only}: $failures failure(s)"; exit 1; }
echo "ok: can_drives${only:+ $only}"
