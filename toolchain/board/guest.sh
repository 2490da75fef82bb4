#!/bin/sh
# Runs inside the emulated aarch64 board (arkin-board-guest.service, from the arkin-io disk at /mnt/io):
#   1. vcan: modprobe vcan, vcan0 up;
#   2. dpkg -i the three packages (debs/);
#   3. arkin-arm --lockstep on vcan0 (a transient unit) and arkin.service in lockstep on vcan0: a drop-in runs the
#      installed /etc/arkin/scene.toml for FRAMES frames with --can vcan0, the hash sink, the per-frame lines and the
#      summary (the options of tests/cross/compare_runs.sh); the drives on the bus follow the master's simulated
#      time (hal/can/lockstep_barrier.hpp), so the run is compared with x86-64's;
#   4. arkin-arm on vcan0 on the wall clock and arkin.service in real time on vcan0 for VCAN_SECONDS s (checked);
#   5. results/ on the io disk: the lockstep outputs, both summaries, the journals, the phase times.
# Every step appends "board: <step> <status> <seconds>" to results/steps.txt; the harness reads it.
io=/mnt/io
res=$io/results
mkdir -p "$res"
. "$io/board.env"  # FRAMES, VCAN_SECONDS
t_start=$(date +%s)
step() {  # step NAME STATUS
  echo "board: $1 $2 $(($(date +%s) - t_start))" | tee -a "$res/steps.txt"
}
uname -a > "$res/uname.txt"
nproc >> "$res/uname.txt"

if modprobe vcan && ip link add vcan0 type vcan && ip link set up vcan0; then
  step vcan ok
else
  step vcan FAIL
fi
ip -details link show vcan0 > "$res/vcan0.txt" 2>&1

if dpkg -i "$io"/debs/*.deb > "$res/dpkg.log" 2>&1; then
  step dpkg ok
else
  step dpkg FAIL
  exit 1
fi
dpkg -l 'arkin*' >> "$res/dpkg.log" 2>&1
/usr/bin/arkin version > "$res/version.txt" 2>&1

# wait_service UNIT LIMIT_S: until UNIT is no longer active (or LIMIT_S s); prints its exit status.
wait_service() {
  n=0
  while systemctl is-active -q "$1" && [ $n -lt "$2" ]; do
    sleep 1
    n=$((n + 1))
  done
  systemctl show -p ExecMainStatus --value "$1"
}

# ---- The lockstep run, through the packaged service, against arkin-arm --lockstep on vcan0.
mkdir -p /etc/systemd/system/arkin.service.d /var/lib/arkin/lockstep
systemd-run --unit arkin-arm-lockstep -p StandardOutput=file:/var/lib/arkin/lockstep-arm.log \
  /usr/bin/arkin-arm --can vcan0 --nodes 1-6 --lockstep > /dev/null 2>&1
sleep 2
if systemctl is-active -q arkin-arm-lockstep; then step arkin-arm-lockstep ok; else step arkin-arm-lockstep FAIL; fi
cat > /etc/systemd/system/arkin.service.d/board-test.conf << EOF
[Service]
ExecStart=
ExecStart=/usr/bin/arkin run --scene /etc/arkin/scene.toml --lockstep --can vcan0 --frames $FRAMES --rt-priority 0 --quiet --sink hash:/var/lib/arkin/lockstep/hashes.txt --summary /var/lib/arkin/lockstep/summary.json --frames-jsonl /var/lib/arkin/lockstep/frames.jsonl --latency-png ""
Restart=no
CPUAffinity=
EOF
systemctl daemon-reload
step lockstep-start ok
systemctl start arkin
status=$(wait_service arkin 7200)
systemctl stop arkin-arm-lockstep
journalctl -u arkin --no-pager > "$res/lockstep.journal" 2>&1
mkdir -p "$res/lockstep"
cp /var/lib/arkin/lockstep/* "$res/lockstep/" 2> /dev/null
cp /var/lib/arkin/lockstep-arm.log "$res/lockstep-arm.log" 2> /dev/null
if [ "$status" = 0 ] && [ -s "$res/lockstep/hashes.txt" ]; then
  step lockstep ok
else
  step lockstep "FAIL(status=$status)"
fi

# ---- arkin-arm on vcan0, the service in real time on vcan0. The demo scene at 480 x 360 and 10 fps (as the vcan
# sandbox's loop_run test: the emulated CPUs are slow), the TPDO watchdog relaxed for a starved guest.
sed -e 's/^interface = "loopback"/interface = "vcan0"/' -e 's/^width = 640/width = 480/' \
  -e 's/^height = 480/height = 360/' -e 's/^fps = 60/fps = 10/' \
  -e 's/^period_ms = 4$/period_ms = 4\nlost_tpdo_limit = 250/' /etc/arkin/scene.toml > /etc/arkin/scene-vcan0.toml
mkdir -p /var/lib/arkin/vcan0
systemd-run --unit arkin-arm-vcan0 -p StandardOutput=file:/var/lib/arkin/vcan0/arm.log \
  /usr/bin/arkin-arm --can vcan0 --nodes 1-6 > /dev/null 2>&1
sleep 2
if systemctl is-active -q arkin-arm-vcan0; then step arkin-arm ok; else step arkin-arm FAIL; fi
cat > /etc/systemd/system/arkin.service.d/board-test.conf << EOF
[Service]
ExecStart=
ExecStart=/usr/bin/arkin run --scene /etc/arkin/scene-vcan0.toml --seconds $VCAN_SECONDS --rt-priority 1 --quiet --sink none --summary /var/lib/arkin/vcan0/summary.json --frames-jsonl /var/lib/arkin/vcan0/frames.jsonl --latency-png ""
Restart=no
CPUAffinity=
EOF
systemctl daemon-reload
systemctl start arkin
status=$(wait_service arkin $((VCAN_SECONDS + 600)))
systemctl stop arkin-arm-vcan0
journalctl -u arkin --no-pager > "$res/vcan0.journal" 2>&1
mkdir -p "$res/vcan0"
cp /var/lib/arkin/vcan0/* "$res/vcan0/" 2> /dev/null
if [ "$status" = 0 ] && [ -s "$res/vcan0/summary.json" ]; then
  step vcan0-run ok
else
  step vcan0-run "FAIL(status=$status)"
fi
step finished ok
sync
