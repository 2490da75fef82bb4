#!/bin/bash
# Inside the vcan sandbox: lockstep over a real SocketCAN interface.
#   1. `arkin run --lockstep --can vcan0` against `arkin-arm --lockstep` equals the loopback lockstep run of the same
#      scene: every frame's hash, every frame line and the summary's deterministic sections
#      (tests/cross/compare_runs.py), so the drives on the bus answer at the same simulated times as in-process;
#      and a different arm on the bus (--model sluggish) makes the runs differ;
#   2. against an arm on the wall clock (no --lockstep) the run is refused after the probe with a clear error, and
#      no frame reached the drives;
#   3. the lockstep arm killed mid-run: the master takes the drives' silence for a safe stop (exit 3), never hangs.
# usage: lockstep_bus.sh ARKIN ARKIN_ARM WORKDIR
set -u
arkin=$1 arm=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
pids=()
cleanup() { for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }
frames=40
sed -e "s#\"../models/#\"$src/models/#" "$src/scenes/demo.toml" > demo.toml
start_arm() {  # start_arm LOG [options]: arkin-arm on vcan0, back once its socket is open (its first line)
  local log=$1
  shift
  "$arm" --can vcan0 --nodes 1-6 "$@" > "$log" 2>&1 & arm_pid=$!; pids+=($arm_pid)
  for _ in $(seq 1 300); do grep -q "^arkin-arm: 6 nodes on vcan0" "$log" && return 0; sleep 0.1; done
  fail "arkin-arm did not start: $(cat "$log")"
}
run() {  # run FOLDER CAN [more options]: a lockstep run of the demo scene into FOLDER
  local out=$1 can=$2
  shift 2
  mkdir -p "$out"
  timeout 300 "$arkin" run --scene demo.toml --lockstep --frames $frames --can "$can" --rt-priority 0 --quiet \
    --sink "hash:$out/hashes.txt" --summary "$out/summary.json" --frames-jsonl "$out/frames.jsonl" --latency-png "" \
    "$@" > "$out/out.txt" 2>&1
}

# ---- 1. loopback against vcan0.
run loopback loopback || fail "the loopback lockstep run failed: $(cat loopback/out.txt)"
start_arm arm.out --lockstep
start=$SECONDS
run bus vcan0 || fail "the lockstep run on vcan0 failed: $(cat bus/out.txt) / arm: $(tail -n 2 arm.out)"
echo "lockstep on vcan0: $frames frames in $((SECONDS - start)) s"
python3 "$src/tests/cross/compare_runs.py" --any-interface loopback bus || fail "the run on vcan0 differs from the loopback run"
grep -q "tpdo_lost\": 0" bus/summary.json || fail "TPDOs lost on vcan0: $(grep -o '"tpdo_lost": [0-9]*' bus/summary.json)"
grep -q '"allocations_after_freeze": 0' bus/summary.json || fail "allocations after freeze on vcan0"
# A second run against the same arm: the probe powers its drives on again, so it equals loopback as well.
run again vcan0 || fail "the second lockstep run on vcan0 failed: $(cat again/out.txt)"
python3 "$src/tests/cross/compare_runs.py" --any-interface loopback again > again/compare.txt \
  || fail "a second run on the same arm differs: $(cat again/compare.txt)"
echo "a second run on the same lockstep arm: $(cat again/compare.txt)"
kill $arm_pid; wait $arm_pid 2>/dev/null
# The comparison sees the bus: a slower arm (--model sluggish) on vcan0 makes the runs differ.
start_arm sluggish_arm.out --lockstep --model sluggish
run sluggish vcan0  # may end in a safe stop: the sluggish drives fall behind the demo's targets
[ -s sluggish/summary.json ] || fail "no summary of the run against the sluggish arm: $(cat sluggish/out.txt)"
python3 "$src/tests/cross/compare_runs.py" --any-interface loopback sluggish > sluggish/compare.txt \
  && fail "a sluggish arm on vcan0 gives the same run as the in-process default arm"
echo "a sluggish arm on vcan0 differs, as it should: $(head -n 1 sluggish/compare.txt)"
kill $arm_pid; wait $arm_pid 2>/dev/null

# ---- 2. an arm on the wall clock: refused after the probe, nothing sent to the drives.
start_arm wall_arm.out
run refused vcan0 && fail "lockstep against an arm on the wall clock ran: $(cat refused/out.txt)"
grep -q "no lockstep echo within 2 s" refused/out.txt || fail "no clear refusal: $(cat refused/out.txt)"
kill $arm_pid; wait $arm_pid 2>/dev/null
# The arm's last status line (printed as it stops) counts every frame it took in.
last_status=$(grep "^arkin-arm: in " wall_arm.out | tail -n 1)
echo "$last_status" | grep -q "^arkin-arm: in 0 " || fail "frames reached the drives before the refusal: $last_status"
echo "refused without a lockstep arm: $(grep -o 'no lockstep echo[^.]*' refused/out.txt); the drives received nothing"

# ---- 3. the lockstep arm killed mid-run.
start_arm killed_arm.out --lockstep
frames=400 run killed vcan0 & run_pid=$!
for _ in $(seq 1 600); do  # until the run has produced frames (at most 60 s)
  [ -s killed/frames.jsonl ] && break
  sleep 0.1
done
kill -9 $arm_pid; wait $arm_pid 2>/dev/null
wait $run_pid; rc=$?
[ $rc -ne 124 ] || fail "the run hung after the arm was killed"
[ $rc -eq 3 ] || fail "exit $rc after the arm was killed (a safe stop is exit 3): $(cat killed/out.txt)"
grep -q '"safe_stop": "TPDOs lost"' killed/summary.json || fail "no 'TPDOs lost' safe stop: $(cat killed/out.txt)"
# The loop itself goes on to its last frame (as in real time), the arm held in the safe stop; one step waited
# for its echo (20 s), the later ones return at once.
echo "arm killed mid-run: exit 3, safe stop 'TPDOs lost', $(grep -o 'CAN vcan0: [0-9]* cycles' killed/out.txt)"
echo "ok: lockstep_bus"
