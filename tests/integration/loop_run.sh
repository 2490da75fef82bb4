#!/bin/bash
# Inside the vcan sandbox: the realtime loop (`arkin run --can vcan0`) driving arkin-arm.
#   1. the arm follows marker 1 while it is tracked (measured positions over CAN vs the loop's targets);
#   2. marker 1 covered (12-14 s of the script): the target is constant and the arm settles on it (hold);
#   3. SIGTERM: exit 0, summary safe_stop "stop requested", the drives end in quick stop;
#   4. kill -9: the drives see the master heartbeat stop and enter quick stop by themselves, and stop moving.
# The guest is one slow CPU (user-mode-linux, and the host is shared): the demo scene is run at 480x360 and
# 10 fps (the script is timed by frame number, so 10 fps still walks through every phase), frame thread at
# SCHED_FIFO 1 and CAN thread at 11 (--rt-priority 1): below arkin-arm (FIFO 80) so the arm is not starved,
# above the capture thread so the CAN cycle and its heartbeat keep their period in the single-CPU guest.
# ARKIN is the firmware build (6 shared libraries, not the host program's 265 through hostfs): it starts in under a
# second in the guest; the waits below still allow 150 s for a loaded host.
# usage: loop_run.sh ARKIN ARKIN_ARM WORKDIR
set -u
arkin=$1 arm=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
pids=()
cleanup() { for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; echo "--- arkin-arm (last line)"; tail -n 1 arm.out; exit 1; }

# lost_tpdo_limit = 250 (1 s): a loaded host starves the whole guest, drives included, for longer than the
# default 100 ms; this test is about tracking, holding and stopping, not the TPDO watchdog (hal_master_test).
sed -e 's/^width = 640/width = 480/' -e 's/^height = 480/height = 360/' -e 's/^fps = 60/fps = 10/' \
  -e 's/^period_ms = 4$/period_ms = 4\nlost_tpdo_limit = 250/' \
  -e "s#\"../models/#\"$src/models/#" "$src/scenes/demo.toml" > demo_vcan.toml
grep -q "^lost_tpdo_limit = 250" demo_vcan.toml || fail "could not relax the TPDO watchdog in the scene"
grep -q "^fps = 10" demo_vcan.toml || fail "could not derive the scene from scenes/demo.toml"

# The frame number of the newest JSON line (0 if none yet).
last_frame() { tail -n 1 "$1" 2>/dev/null | sed -n 's/^{"frame": \([0-9]*\),.*/\1/p' | grep . || echo 0; }
# Waits (at most $3 s) until file $1's newest frame is >= $2, or the process $4 is gone.
wait_frame() {
  local deadline=$((SECONDS + $3))
  while [ "$(last_frame "$1")" -lt "$2" ] && kill -0 "$4" 2>/dev/null; do
    [ $SECONDS -lt $deadline ] || return 1
    sleep 0.5
  done
  kill -0 "$4" 2>/dev/null
}

"$arm" --can vcan0 --nodes 1-6 > arm.out 2>&1 & arm_pid=$!; pids+=($arm_pid)
sleep 0.7
run() {  # run NAME: arkin run in the background, writing NAME.jsonl / NAME.json / NAME.out
  "$arkin" run --scene demo_vcan.toml --can vcan0 --seconds 120 --rt-priority 1 --sink none --quiet \
    --frames-jsonl "$1.jsonl" --summary "$1.json" > "$1.out" 2>&1 &
}

# ---- Run 1: tracking, the occlusion, then SIGTERM.
run track; pid=$!; pids+=($pid)
# Script frame 150 = 15 s: past the occlusion (12-14 s) and the jump (14 s). The JSON lines are buffered: the
# file lags by a few lines, which only makes the run slightly longer.
wait_frame track.jsonl 150 150 $pid || fail "run 1 did not reach frame 150: $(cat track.out)"
kill -TERM $pid
wait $pid; rc=$?
[ $rc -eq 0 ] || fail "exit status $rc after SIGTERM: $(cat track.out)"
grep -q "stopped by signal" track.out || fail "no 'stopped by signal': $(cat track.out)"
sleep 1.2  # one more status line of the arm
after_term=$(tail -n 1 arm.out)
sleep 1.2  # longer than the drives' heartbeat timeout (0.5 s): a drive still watching the master would EMCY now
later=$(tail -n 1 arm.out)

/usr/bin/python3 - track.json track.jsonl <<'PY' || fail "run 1 checks"
import json, sys
s = json.load(open(sys.argv[1]))
frames = [json.loads(l) for l in open(sys.argv[2])]
fps = 10.0
assert s["can"]["safe_stop"] == "stop requested", s["can"]
assert s["can"]["tpdo_lost"] == 0 and s["can"]["send_failures"] == 0, s["can"]
assert s["allocations_after_freeze"] == 0, s["allocations_after_freeze"]
t = lambda f: (f["frame"] - 1) / fps  # the script's time of a frame (firmware_like/synthetic/synthetic_camera.hpp)
err = lambda f: max(abs(a - b) for a, b in zip(f["q_target"], f["q_shown"]))

# (a) tracking: the circle in reach, 1-6 s. The guest's timing is not ours: a loaded host stalls the whole guest
# for seconds (gaps of up to 3.9 s between frames measured with two busy loops on the host), and the frames, the
# CAN cycle and the drives stall together. So the check is in frame order, not in time: each measured position
# must lie near the path the targets traced over the frames before it. The arm's lag (the CAN link ramps to each
# target over one frame period, then the motor model) is 1-2 frames; the window is 5 frames (0.5 s of script).
# The arm first travels from its rest pose: the window starts once it is on the path (within 0.05 rad, by 3 s at
# the latest). Around 3.2 s the target asks joint 1 for ~2 rad/s, beyond the drives' velocity limit: the arm falls
# behind for about half a second and catches up, hence bounds on the median and 80th percentile.
WINDOW = 5
def path_error(i):  # max-norm distance from q_shown of frame i to the targets' path over frames i-WINDOW..i,
    # each segment of the path sampled at tenths (finer than the drives' lag resolves)
    q, best = frames[i]["q_shown"], 1e9
    for k in range(max(0, i - WINDOW), i):
        a, b = frames[k]["q_target"], frames[k + 1]["q_target"]
        for s in range(11):
            best = min(best, max(abs(x - (p + (r - p) * s / 10.0)) for x, p, r in zip(q, a, b)))
    return best
circle = [(f, path_error(i)) for i, f in enumerate(frames)
          if 1.0 <= t(f) < 6.0 and f["sensor"] == "tracking" and f["ik"] == "ok"]
caught_up = next((f for f, x in circle if x <= 0.05), None)
assert caught_up is not None and t(caught_up) <= 3.0, "the arm never caught up with marker 1 by 3 s"
e = sorted(x for f, x in circle if t(f) >= t(caught_up))
assert len(e) >= 25, "only %d tracked frames" % len(e)
p50, p80, worst = e[len(e) // 2], e[int(0.8 * (len(e) - 1))], e[-1]
# Measured on this 2-core host: p50 0.0064-0.0069 / p80 0.013-0.015 rad on a quiet host, p50 0.0025-0.0082 /
# p80 0.017-0.066 with two busy loops on it. The same runs with the arm 0.5 s later than it was never come within
# 0.05 rad of the path; an arm that does not follow misses by tenths of a radian (the circle moves joint 3 by ~1 rad).
TOL_P50, TOL_P80 = 0.03, 0.12
print("tracking %.1f-6 s: %d frames, |q_shown - targets' path over %d frames| p50 %.4f p80 %.4f max %.4f rad "
      "(tolerance p50 %.2f, p80 %.2f)" % (t(caught_up), len(e), WINDOW, p50, p80, worst, TOL_P50, TOL_P80))
assert p50 <= TOL_P50 and p80 <= TOL_P80, "the arm does not follow marker 1"

# (b) marker 1 covered, 12-14 s: the loop holds its last target, and the arm settles on it.
# A loaded guest drops frames (12 of the 20 were left in one run with two busy loops on the host).
held = [f for f in frames if 12.0 <= t(f) < 14.0 and f["sensor"] == "lost, holding"]
assert len(held) >= 5, "only %d frames holding in 12-14 s: %r" % (len(held), sorted({f["sensor"] for f in frames}))
targets = {tuple(f["q_target"]) for f in held}
assert len(targets) == 1, "q_target moves while marker 1 is lost: %d distinct" % len(targets)
# Just before the cover the target swings back from the unreachable excursion: the arm starts the hold up to
# ~1.5 rad away and travels at the drives' velocity limit, arriving 0.5-1 s into the hold on a quiet host. A loaded
# host delays the arrival, not the outcome: the CAN link steps each target by at most the velocity limit times the
# nominal period, so cycles the starved guest misses slow the arm down (1.9 s with two busy loops and two builds on
# the host). So the check is on the arm's progress, not on a time: the error falls frame after frame (the arm never
# moves away from the held target by more than the tolerance), and the arm is within the tolerance from some frame
# of the hold to its end (or, on a guest starved for most of the hold, has covered nine tenths of the way).
errors = [err(f) for f in held]
trace = " ".join("%.1f:%.4f" % (t(f), e) for f, e in zip(held, errors))
TOL_HOLD = 0.005
rises = [(t(held[i]), errors[i] - errors[i - 1]) for i in range(1, len(held)) if errors[i] > errors[i - 1] + TOL_HOLD]
assert not rises, "the arm moves away from the held target: (t, error) %s" % trace
first_in = next((i for i, e in enumerate(errors) if e <= TOL_HOLD), None)
if first_in is None:
    # A guest starved for most of the hold: the arm may still be on its way at the end. It must then have covered
    # nine tenths of the way (an arm that does not move towards the target never does).
    assert errors[-1] <= 0.1 * errors[0], "the arm does not settle on the held target: (t, error) %s" % trace
    print("hold 12-14 s: %d frames, target constant; the arm still on its way at the end of the hold (a starved "
          "guest), error %.4f of %.4f rad left: %s" % (len(held), errors[-1], errors[0], trace))
else:
    hold_err = max(errors[first_in:])
    assert hold_err <= TOL_HOLD, "the arm leaves the held target after settling: (t, error) %s" % trace
    print("hold 12-14 s: %d frames, target constant; settled %.1f s into it, then |q_shown - q_target| <= %.5f rad "
          "(tolerance %.3f)" % (len(held), t(held[first_in]) - t(held[0]), hold_err, TOL_HOLD))
print("SIGTERM: exit 0, safe_stop '%s'" % s["can"]["safe_stop"])
PY
nodes_in() {  # nodes_in STATE LINE: how many drives the arm's status line shows in STATE
  echo "$2" | grep -o "| [0-9] [a-z-]* [a-z-]* pos" | grep -c " $1 pos"
}
# The safe end: quick stop, then each drive disabled (0x0000 from quick stop), its heartbeat consumer off, NMT
# pre-operational; the master's silence afterwards raises no EMCY 0x8130.
[ "$(nodes_in switch-on-disabled "$after_term")" -eq 6 ] || fail "after SIGTERM the drives are not disabled: $after_term"
[ "$(echo "$after_term" | grep -o "| [0-9] pre-operational " | wc -l)" -eq 6 ] \
  || fail "after SIGTERM the drives are not NMT pre-operational: $after_term"
emcy() { echo "$1" | grep -o "emcy [0-9]*" | tr '\n' ' '; }
[ "$(emcy "$after_term")" = "$(emcy "$later")" ] || fail "EMCY after the safe end: $after_term / $later"
echo "arkin-arm after SIGTERM: 6 drives disabled and pre-operational, no EMCY after 1.2 s of silence"

# ---- Run 2: kill -9 mid-run (no goodbye on the bus): the drives' master heartbeat consumer (500 ms,
# written to 0x1016 by the bring-up) must quick-stop them on its own.
run killed; pid=$!; pids+=($pid)
wait_frame killed.jsonl 30 150 $pid || fail "run 2 did not reach frame 30: $(cat killed.out)"
before=$(tail -n 1 arm.out)
[ "$(nodes_in operation-enabled "$before")" -eq 6 ] || fail "drives not enabled while arkin runs: $before"
kill -9 $pid
wait $pid 2>/dev/null
sleep 2.3  # > heartbeat timeout 0.5 s + the quick-stop ramp + one status line period
first=$(tail -n 1 arm.out)
sleep 1.2
second=$(tail -n 1 arm.out)
[ "$(nodes_in quick-stop "$second")" -eq 6 ] || fail "after kill -9 the drives are not in quick stop: $second"
pos() { echo "$1" | grep -o "pos [-0-9]*" | tr '\n' ' '; }
[ "$(pos "$first")" = "$(pos "$second")" ] || fail "the drives still move after kill -9: $(pos "$first") / $(pos "$second")"
[ "$(emcy "$before")" != "$(emcy "$second")" ] || fail "no EMCY from the drives after kill -9"
echo "arkin-arm after kill -9: 6 drives in quick stop (heartbeat timeout, EMCY sent), positions constant: $(pos "$second")"
kill $arm_pid; wait $arm_pid 2>/dev/null
echo "ok: loop_run"
