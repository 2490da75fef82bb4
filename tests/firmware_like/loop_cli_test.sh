#!/usr/bin/env bash
# End-to-end tests of `arkin run` / `arkin demo` (registered in tests/firmware_like/loop.cmake).
#   loop_cli_test.sh CASE ARKIN SOURCE_DIR WORK_DIR
set -euo pipefail
case_name=$1 arkin=$2 src=$3 work=$4
check="python3 $src/tests/firmware_like/check_loop_summary.py"
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*"; exit 1; }

case $case_name in
  lockstep-2000)
    # 2,000 frames of the demo (the whole script and a third): no allocation on the realtime path through
    # marker loss, jumps, unreachable and near-singular targets; every frame reaches the JSON lines.
    "$arkin" demo --scene "$src/scenes/demo.toml" --lockstep --frames 2000 --sink none --quiet \
      --summary s.json --latency-png latency.png --frames-jsonl frames.jsonl > out.txt
    $check s.json --frames 2000 --jsonl frames.jsonl --script-cases --can
    test -s latency.png || fail "no latency.png"
    grep -q "allocations after start-up 0" out.txt || fail "summary line: $(cat out.txt)"
    ;;
  realtime)
    # Threads, real clocks, the video sink: a few seconds of the live loop.
    "$arkin" demo --scene "$src/scenes/demo.toml" --seconds 4 --sink "png:frames/f_%04d.png:30" "mp4:demo.mp4" \
      --summary s.json --latency-png latency.png --quiet > out.txt
    $check s.json --min-frames 60 --can
    compgen -G "frames/f_*.png" > /dev/null || fail "no PNG frames"
    test -s demo.mp4 || fail "no video"
    python3 - s.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
assert "can_wakeup" in s["stages"], "no CAN wake-up histogram"
assert s["stages"]["can_wakeup"]["count"] > 500, s["stages"]["can_wakeup"]
assert s["can"]["cycles"] > 500, s["can"]
PY
    ;;
  sigterm)
    # SIGTERM: the arm is quick-stopped, outputs are flushed, exit 0.
    "$arkin" run --scene "$src/scenes/demo.toml" --sink none --summary s.json --latency-png l.png --quiet \
      > out.txt 2>&1 &
    pid=$!
    sleep 3
    kill -TERM $pid
    wait $pid || fail "exit status $? after SIGTERM: $(cat out.txt)"
    grep -q "stopped by signal" out.txt || fail "$(cat out.txt)"
    $check s.json --min-frames 10 --can
    ;;
  bad-input)
    if "$arkin" run --scene no_such_scene.toml > out.txt 2>&1; then fail "a missing scene was accepted"; fi
    grep -q "no_such_scene.toml" out.txt || fail "$(cat out.txt)"
    sed 's/^mode = "interactive"/mode = "interactive"\nunknown_key = 1/' "$src/scenes/demo.toml" > bad.toml
    sed -i "s#\"../models/#\"$src/models/#" bad.toml
    if "$arkin" run --scene bad.toml > out.txt 2>&1; then fail "an unknown key was accepted"; fi
    grep -q "bad.toml:4: unknown_key" out.txt || fail "$(cat out.txt)"
    if "$arkin" demo --scene "$src/scenes/demo.toml" --can vcan_missing --frames 5 > out.txt 2>&1; then
      fail "a missing CAN interface was accepted"
    fi
    grep -q "vcan_missing" out.txt || fail "$(cat out.txt)"
    if "$arkin" demo --scene "$src/scenes/demo.toml" --camera no_such_video.mp4 --frames 5 > out.txt 2>&1; then
      fail "a missing video was accepted"
    fi
    grep -q "no_such_video.mp4" out.txt || fail "$(cat out.txt)"
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "ok: $case_name"
