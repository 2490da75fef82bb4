#!/bin/bash
# can-stream on the in-process bus while stress-ng keeps both cores busy, RUNS times as the finding ran it (default
# priority: SCHED_FIFO 90 where permitted) and RUNS times without SCHED_FIFO (--rt-priority 0), where the load
# really delays the cycle thread: not one spurious safe stop. A late master must not take its drives'
# heartbeats, which come while it is late, for lost ones.
# usage: can_stream_under_load.sh ARKIN [RUNS]
set -u
arkin=$1 runs=${2:-20}
command -v stress-ng > /dev/null || { echo "FAIL: stress-ng is missing (toolchain/bootstrap installs it)"; exit 1; }
stress-ng --cpu 2 --cpu-method matrixprod --timeout 300s --quiet & load=$!
trap 'kill $load 2>/dev/null; wait 2>/dev/null' EXIT
sleep 1
stops=0 failed=0
for i in $(seq $((2 * runs))); do
  priority=()
  [ "$i" -gt "$runs" ] && priority=(--rt-priority 0)
  out=$("$arkin" can-stream --can loopback --nodes 1-6 --hold --cycles 200 "${priority[@]}" 2>&1); rc=$?
  if echo "$out" | grep -q "SAFE STOP"; then stops=$((stops + 1)); echo "run $i: $(echo "$out" | grep 'SAFE STOP')"; fi
  [ $rc -eq 0 ] || { failed=$((failed + 1)); echo "run $i: exit $rc"; }
done
echo "$((2 * runs)) loaded loopback runs ($runs at the default priority, $runs without SCHED_FIFO): $stops safe stops, $failed failed"
[ $stops -eq 0 ] && [ $failed -eq 0 ]
