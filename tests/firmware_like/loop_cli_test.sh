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
    # The demo detects at half resolution: the full-resolution window around a marker the decimated search lost
    # keeps the sensor (measured 1793 frames; 1807 at full resolution, 1236 decimated without the window).
    python3 -c "import json, sys; d = json.load(open('s.json'))['detection']; sys.exit(0 if d['frames_with_sensor'] >= 1770 else 'sensor seen in %d frames' % d['frames_with_sensor'])"
    test -s latency.png || fail "no latency.png"
    grep -q "allocations after start-up 0" out.txt || fail "summary line: $(cat out.txt)"
    ;;
  own-drives)
    # The demo on an arm's own drives, written in the scene ([[can.drive]]: nodes 11-16, 17-bit encoders behind
    # 100:1 gears, one motor reversed, a home offset): brought up, streamed, quick-stopped and ended safely.
    python3 - "$src/scenes/demo.toml" > own.toml <<'PY'
import re, sys
text = open(sys.argv[1]).read().replace('"../models/', '"%s/models/' % sys.argv[1].rsplit("/scenes/", 1)[0])
drives = '[can]\nenabled = true\ninterface = "loopback"\nperiod_ms = 4\n[can.defaults]\ncounts_per_rev = 131072\ngear_ratio = 100\n'
for n in range(11, 17):
    drives += "[[can.drive]]\nnode = %d\n%s" % (n, "sign = -1\nhome_offset_counts = 31000\n" if n == 13 else "")
print(re.sub(r"\[can\]\n(?:[a-z_]+ = .*\n)+", drives, text, count=1))
PY
    grep -q "node = 16" own.toml || fail "the scene was not rewritten: $(grep -n -A5 '\[can' own.toml)"
    "$arkin" run --scene own.toml --lockstep --frames 300 --sink none --quiet --summary s.json --latency-png l.png > out.txt
    $check s.json --frames 300 --can
    grep -q "CAN safe end: 6 drive(s) disabled and pre-operational" out.txt || fail "no safe end: $(cat out.txt)"
    ;;
  patterns)
    # The demo with ARToolKit pattern markers (scenes/pattern_demo.toml): both found through the script, nothing
    # on the heap, the arm streamed as with coded markers.
    "$arkin" demo --scene "$src/scenes/pattern_demo.toml" --lockstep --frames 600 --sink none --quiet \
      --summary s.json --latency-png latency.png > out.txt
    $check s.json --frames 600 --can
    python3 - s.json <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))["detection"]
# Measured 600 and 549 (the script hides the sensor for 39 frames; the coded demo finds it in 561).
assert d["frames_with_base"] == 600, d
assert d["frames_with_sensor"] >= 530, d
print("pattern markers found:", d)
PY
    # A pattern file that is not there, or not a pattern: a clear error naming it, no run.
    sed -e "s#\"patterns/k.patt\"#\"$src/scenes/patterns/missing.patt\"#" -e "s#\"patterns/a.patt\"#\"$src/scenes/patterns/a.patt\"#" \
      -e "s#\"../models/#\"$src/models/#" "$src/scenes/pattern_demo.toml" > missing.toml
    if "$arkin" run --scene missing.toml --frames 5 > out.txt 2>&1; then fail "a missing pattern file was accepted"; fi
    grep -q "markers: id 1: pattern_file .*missing.patt: no such file" out.txt || fail "$(cat out.txt)"
    sed -e "s#\"patterns/a.patt\"#\"$src/scenes/patterns/a.pgm\"#" -e "s#\"patterns/k.patt\"#\"$src/scenes/patterns/k.patt\"#" \
      -e "s#\"../models/#\"$src/models/#" "$src/scenes/pattern_demo.toml" > not_patt.toml
    if "$arkin" run --scene not_patt.toml --frames 5 > out.txt 2>&1; then fail "a picture was accepted as .patt"; fi
    grep -q "a.pgm:1: 'P2' is not an integer 0..255" out.txt || fail "$(cat out.txt)"
    sed -e "s#\"patterns/k.patt\"#\"$src/scenes/patterns/a.patt\"#" -e "s#\"patterns/a.patt\"#\"$src/scenes/patterns/a.patt\"#" \
      -e "s#\"../models/#\"$src/models/#" "$src/scenes/pattern_demo.toml" > twice.toml
    if "$arkin" run --scene twice.toml --frames 5 > out.txt 2>&1; then fail "one pattern for two markers was accepted"; fi
    grep -q "markers: id 1: pattern_file .*a.patt is marker 0's too" out.txt || fail "$(cat out.txt)"
    ;;
  realtime)
    # Threads, real clocks, the video sink: a few seconds of the live loop.
    "$arkin" demo --scene "$src/scenes/demo.toml" --seconds 4 --sink "png:frames/f_%04d.png:30" "mp4:demo.mp4" \
      --summary s.json --latency-png latency.png --quiet > out.txt
    # 240 frames at 60 fps in a release build; under AddressSanitizer, with other tests on the 2 cores, the
    # synthetic camera alone may take 20-30 ms a frame (48 frames were seen once): 30 is the floor.
    $check s.json --min-frames 30 --can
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
  replay)
    # The seed's first mode: a pre-computed simulation replayed at marker 0, streamed to the arm.
    "$arkin" simulate --model "$src/models/seed_arm.toml" --script "$src/models/scripts/seed_arm_wave.toml" \
      --duration 3 --dt 0.005 --out wave.csv --quiet
    "$arkin" run --scene "$src/scenes/replay.toml" --trajectory wave.csv --lockstep --frames 240 --sink none --quiet \
      --summary s.json --latency-png l.png --frames-jsonl frames.jsonl > out.txt
    $check s.json --frames 240 --jsonl frames.jsonl --can
    python3 - s.json frames.jsonl wave.csv <<'PY'
import csv, json, sys
s = json.load(open(sys.argv[1]))
assert s["config"]["mode"] == "replay", s["config"]
assert s["ik"]["solves"] == 0, s["ik"]
frames = [json.loads(l) for l in open(sys.argv[2])]
rows = [list(map(float, r)) for r in list(csv.reader(open(sys.argv[3])))[1:]]
# The wave ends away from where it starts: after each play the targets go back to its start on the ramp (the
# clip's time held at 0), then it plays again from t = 0.
returning = [f for f in frames if f["switching"]]
assert returning and s["config"]["replay_returns"] >= 1, s["config"]
assert all(f["replay_t_s"] == 0.0 for f in returning), returning[0]
worst = 0.0
for f in frames:
    if not f["targets_valid"] or f["switching"]:
        continue
    t = f["replay_t_s"]
    row = min(rows, key=lambda r: abs(r[0] - t))
    worst = max(worst, max(abs(a - b) for a, b in zip(f["q_target"], row[1:7])))
# The replayed targets are the simulation's samples (the nearest row here, interpolated in the loop).
assert worst < 0.02, worst
print("replay targets follow the trajectory, worst", worst, "with", len(returning), "frames of returns")
# Torques: the trajectory's own, said so.
header = list(csv.reader(open(sys.argv[3])))[0]
tau_at = [header.index("tau%d" % (i + 1)) for i in range(6)]
def interpolated(t, column):
    for a, b in zip(rows, rows[1:]):
        if a[0] <= t <= b[0]:
            return a[column] + (t - a[0]) / (b[0] - a[0]) * (b[column] - a[column])
    return rows[-1][column]
worst_tau = 0.0
for f in frames:
    if f["switching"]:  # the return's motion is no sample: its torques are computed (RNEA)
        assert f["tau_source"] == "computed", f
        continue
    assert f["tau_source"] == "trajectory", f
    t = f["replay_t_s"]
    worst_tau = max(worst_tau, max(abs(a - interpolated(t, c)) for a, c in zip(f["tau"], tau_at)))
assert worst_tau < 1e-3, worst_tau
PY
    # The same motion without torque columns: RNEA computes the torques from the joint motion, marked as
    # computed, and they agree with the simulation's (at the default 1 ms step; the 5 ms one above rings).
    "$arkin" simulate --model "$src/models/seed_arm.toml" --script "$src/models/scripts/seed_arm_wave.toml" \
      --duration 3 --out fine.csv --quiet
    python3 -c "import csv; w = csv.writer(open('q_only.csv', 'w')); [w.writerow(r[:7]) for r in csv.reader(open('fine.csv'))]"
    "$arkin" run --scene "$src/scenes/replay.toml" --trajectory q_only.csv --lockstep --frames 240 --sink none --quiet \
      --summary s2.json --latency-png l2.png --frames-jsonl frames2.jsonl > out.txt
    python3 - frames2.jsonl fine.csv <<'PY'
import csv, json, sys
frames = [json.loads(l) for l in open(sys.argv[1])]
table = list(csv.reader(open(sys.argv[2])))
header, rows = table[0], [list(map(float, r)) for r in table[1:]]
tau_at = [header.index("tau%d" % (i + 1)) for i in range(6)]
scale = max(abs(r[c]) for r in rows for c in tau_at)
worst = 0.0
for f in frames:
    assert f["tau_source"] == "computed", f
    if f["switching"]:  # the return to the clip's start
        continue
    t = f["replay_t_s"]
    # The motors' setpoints bend every second: the torque steps there, and differences over +-5 ms average it.
    if abs(t - round(t)) < 0.02:
        continue
    row = min(rows, key=lambda r: abs(r[0] - t))
    worst = max(worst, max(abs(a - row[c]) for a, c in zip(f["tau"], tau_at)))
assert worst < 0.1, (worst, scale)  # measured 0.034 N m of 7.95
print("computed torques agree with the simulation's: worst", worst, "of", scale)
PY
    ;;
  other-solvers)
    # Results from other solvers: the same simulation written as a MuJoCo-style and a Simscape-style log (other
    # column names and order, ms, degrees, N mm, a flipped and offset shoulder), replayed through the shipped
    # mappings: the loop's targets and torques are the original's.
    "$arkin" simulate --model "$src/models/seed_arm.toml" --script "$src/models/scripts/seed_arm_wave.toml" \
      --duration 3 --out sim.csv --quiet
    python3 - sim.csv <<'PY'
import csv, math, sys
table = list(csv.reader(open(sys.argv[1])))
header, rows = table[0], [list(map(float, r)) for r in table[1:]][::5]  # a 5 ms log
col = {name: i for i, name in enumerate(header)}
names = ["base", "shoulder", "elbow", "wrist_1", "wrist_2", "wrist_3"]
with open("mujoco.csv", "w") as f:
    w = csv.writer(f)
    # Velocities first, then time, positions, torques: columns are found by name.
    w.writerow(["qvel_" + n for n in names] + ["time"] + ["qpos_" + n for n in names] + ["qfrc_actuator_" + n for n in names])
    for r in rows:
        w.writerow([r[col["qd%d" % (i + 1)]] for i in range(6)] + [r[0]] + [r[col["q%d" % (i + 1)]] for i in range(6)] +
                   [r[col["tau%d" % (i + 1)]] for i in range(6)])
joints = ["base1", "shoulder1", "elbow1", "wrist1", "wrist2", "wrist3"]
with open("simscape.csv", "w") as f:
    w = csv.writer(f)
    w.writerow(["Time"] + [j + ".q" for j in joints] + [j + ".t" for j in joints])
    for r in rows:
        q = [r[col["q%d" % (i + 1)]] for i in range(6)]
        tau = [r[col["tau%d" % (i + 1)]] for i in range(6)]
        q[1], tau[1] = math.pi / 2 - q[1], -tau[1]  # the shoulder: sign -1, offset 90 degrees
        w.writerow([r[0] * 1000.0] + [math.degrees(v) for v in q] + [v * 1000.0 for v in tau])
PY
    for tool in mujoco simscape; do
      "$arkin" run --scene "$src/scenes/replay.toml" --trajectory $tool.csv \
        --mapping "$src/models/mappings/${tool}_seed_arm.map.toml" --lockstep --frames 150 --sink none --quiet \
        --summary s_$tool.json --latency-png l_$tool.png --frames-jsonl f_$tool.jsonl > out.txt 2>&1 ||
        fail "$tool: $(cat out.txt)"
      python3 - f_$tool.jsonl sim.csv <<'PY'
import csv, json, sys
frames = [json.loads(l) for l in open(sys.argv[1])]
table = list(csv.reader(open(sys.argv[2])))
header, rows = table[0], [list(map(float, r)) for r in table[1:]][::5]
col = {name: i for i, name in enumerate(header)}
def at(t, name):
    for a, b in zip(rows, rows[1:]):
        if a[0] <= t <= b[0]:
            return a[col[name]] + (t - a[0]) / (b[0] - a[0]) * (b[col[name]] - a[col[name]])
    return rows[-1][col[name]]
worst_q = worst_tau = 0.0
for f in frames:
    if f["switching"]:  # the return to the clip's start
        continue
    assert f["tau_source"] == "trajectory", f
    t = f["replay_t_s"]
    worst_q = max(worst_q, max(abs(f["q_target"][i] - at(t, "q%d" % (i + 1))) for i in range(6)))
    worst_tau = max(worst_tau, max(abs(f["tau"][i] - at(t, "tau%d" % (i + 1))) for i in range(6)))
assert worst_q < 1e-4 and worst_tau < 1e-3, (sys.argv[1], worst_q, worst_tau)
PY
    done
    # The same log streamed to the arm through the same mapping (can-stream needs the model for the joint names).
    "$arkin" can-stream --can loopback --robot "$src/models/seed_arm.toml" --trajectory mujoco.csv \
      --mapping "$src/models/mappings/mujoco_seed_arm.map.toml" --report stream.json > out.txt 2>&1 || fail "$(cat out.txt)"
    python3 - stream.json sim.csv <<'PY'
import csv, json, sys
report = json.load(open(sys.argv[1]))
last = list(map(float, list(csv.reader(open(sys.argv[2])))[-1]))
assert report["shut_down_ok"] and report["tpdo_lost"] == 0, report
worst = max(abs(a - b) for a, b in zip(report["final_targets"], last[1:7]))
assert worst < 1e-3, (report["final_targets"], last[1:7])
PY
    # Mistakes are named: a column the log lacks, a joint the model lacks, a position outside the limits (in the
    # log's degrees, with its line).
    sed 's/qvel_elbow/qvel_elbow_x/' mujoco.csv > missing.csv
    if "$arkin" run --scene "$src/scenes/replay.toml" --trajectory missing.csv \
      --mapping "$src/models/mappings/mujoco_seed_arm.map.toml" --frames 2 > out.txt 2>&1; then fail "a missing column"; fi
    grep -q 'missing.csv: no column "qvel_elbow" (the velocity of q3 in .*mujoco_seed_arm.map.toml)' out.txt || fail "$(cat out.txt)"
    printf 'time = "time"\nposition = "qpos_{joint}"\n[joints.knee]\nsign = -1\n' > knee.map.toml
    if "$arkin" run --scene "$src/scenes/replay.toml" --trajectory mujoco.csv --mapping knee.map.toml --frames 2 \
      > out.txt 2>&1; then fail "an unknown joint"; fi
    grep -q 'knee.map.toml:3.*joints.knee: the model has no moving joint named "knee"' out.txt || fail "$(cat out.txt)"
    python3 -c "
import csv; t = list(csv.reader(open('simscape.csv'))); t[3][3] = '500'; csv.writer(open('far.csv', 'w')).writerows(t)"
    if "$arkin" run --scene "$src/scenes/replay.toml" --trajectory far.csv \
      --mapping "$src/models/mappings/simscape_seed_arm.map.toml" --frames 2 > out.txt 2>&1; then fail "far"; fi
    grep -q 'far.csv:4: column 4 (elbow1.q): 500 is outside the joint.s limits \[.*\] (--clamp to clamp)' out.txt ||
      fail "$(cat out.txt)"
    ;;
  pen-pick)
    # The pen inside the loop: the synthetic pen world (the pen touching the three points of a known frame, every
    # 10 s), picked live twice over 21 s, written back into the scene like `arkin pen pick-frame` does.
    sed "s#\"../models/#\"$src/models/#" "$src/scenes/pen_demo.toml" > pen.toml
    printf '\n[pen]\nmarker = 5\ntip = [0.003, -0.120, -0.006]\n' >> pen.toml
    "$arkin" run --scene pen.toml --pick-frame flange --lockstep --frames 630 --sink none --quiet --summary s.json \
      --latency-png l.png > out.txt 2>&1 || fail "$(cat out.txt)"
    grep -q 'pen: frame .*: picked \[\[frames\]\] "flange" at .* wrote pen.toml' out.txt || fail "$(cat out.txt)"
    python3 - s.json pen.toml <<'PY'
import json, math, sys, tomllib
s = json.load(open(sys.argv[1]))
assert s["pen"] == {"frame": "flange", "picked": 2, "refused": 0, "restarted": 0, "written": 2}, s["pen"]
assert s["allocations_after_freeze"] == 0, s["allocations_after_freeze"]
frames = {f["name"]: f for f in tomllib.load(open(sys.argv[2], "rb"))["frames"]}
f = frames["flange"]
assert f["marker"] == 0, f
t, q = f["pose"]["translation"], f["pose"]["quaternion"]
# The pen world's flange (firmware_like/pen/pen_script.cpp): 9 cm, 7 cm, 2 cm from marker 0, 25 deg about z.
error_mm = 1e3 * math.dist(t, [0.09, 0.07, 0.02])
half = math.radians(25) / 2
dot = abs(q[0] * math.cos(half) + q[3] * math.sin(half))
angle_deg = math.degrees(2 * math.acos(min(1.0, dot)))
assert error_mm < 2.0 and angle_deg < 1.0, (error_mm, angle_deg)
print("picked live: %.2f mm, %.2f deg from the truth" % (error_mm, angle_deg))
PY
    # Without a [pen] table there is nothing to pick with.
    if "$arkin" run --scene "$src/scenes/demo.toml" --pick-frame flange --frames 2 > out.txt 2>&1; then fail "no [pen]"; fi
    grep -q -- '--pick-frame: .*demo.toml has no \[pen\] table' out.txt || fail "$(cat out.txt)"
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
    if "$arkin" run --scene "$src/scenes/replay.toml" --trajectory no_such.csv --frames 5 > out.txt 2>&1; then
      fail "a missing trajectory was accepted"
    fi
    grep -q "no_such.csv" out.txt || fail "$(cat out.txt)"
    # An interactive scene whose trajectory (for the live view's switch to replay) is missing still runs, warned.
    sed "s#\"../models/#\"$src/models/#" "$src/scenes/demo.toml" > missing_trajectory.toml
    printf '\n[replay]\ntrajectory = "no_such_clip.csv"\n' >> missing_trajectory.toml
    "$arkin" run --scene missing_trajectory.toml --lockstep --frames 3 --sink none --rt-priority 0 --quiet \
      --summary missing_trajectory.json --latency-png "" > out.txt 2>&1 || fail "interactive without its clip: $(cat out.txt)"
    grep -q "no_such_clip.csv: no such file.*switching to replay is off" out.txt || fail "no warning: $(cat out.txt)"
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "ok: $case_name"
