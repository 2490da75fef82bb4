#!/usr/bin/env bash
# `make board-test`: the arm64 packages on an emulated aarch64 board (toolchain/board/build-rootfs.sh: Debian's
# kernel, a debootstrap root file system, qemu-system-aarch64 in software emulation), against the x86-64 firmware
# build on this host.
#   guest (toolchain/board/guest.sh): vcan0, dpkg -i, `arkin-arm --lockstep` on vcan0 and arkin.service for FRAMES
#          lockstep frames on vcan0 with the hash sink, then arkin-arm on vcan0 and arkin.service in real time on
#          vcan0 for VCAN_SECONDS s;
#   host:  the same lockstep run of the same packaged scene with ARKIN_X86 (build/firmware/bin/arkin) and its
#          in-process arm, and
#          tests/cross/compare_runs.py on both: frame hashes, frame lines, the summary's deterministic sections.
# Prints each phase's time and PASS or FAIL; exit 0 only on PASS.
# usage: toolchain/board/run-board.sh DEBS_DIR ARKIN_X86 FRAMES [BOARD_DIR] [VCAN_SECONDS]
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
debs=$(realpath "$1") x86=$(realpath "$2") frames=$3
dir=$(mkdir -p "${4:-build/board}" && cd "${4:-build/board}" && pwd)
vcan_seconds=${5:-20}
work=$dir/run
fail() {
  echo "board-test: FAIL: $*"
  exit 1
}
phase_start=$SECONDS
phase() {  # phase NAME: prints the time since the previous phase
  printf 'board-test: %-28s %5d s\n' "$1" $((SECONDS - phase_start))
  phase_start=$SECONDS
}
t_all=$SECONDS

"$here/build-rootfs.sh" "$dir" || fail "the root file system could not be built"
phase "rootfs (build or cache)"

shopt -s nullglob
packages=("$debs"/arkin_*_arm64.deb "$debs"/arkin-arm_*_arm64.deb "$debs"/arkin-data_*_all.deb)
[ ${#packages[@]} -eq 3 ] || fail "expected arkin, arkin-arm (arm64) and arkin-data in $debs: make package-arm"
rm -rf "$work" && mkdir -p "$work/io/debs" "$work/io/results" || exit 1
cp "${packages[@]}" "$work/io/debs/"
cp "$here/guest.sh" "$work/io/guest.sh"
printf 'FRAMES=%d\nVCAN_SECONDS=%d\n' "$frames" "$vcan_seconds" > "$work/io/board.env"
mkfs.ext4 -q -F -L arkin-io -d "$work/io" "$work/io.ext4" 512M || fail "mkfs.ext4 of the io disk"

# ---- The board: boot, run guest.sh, power off. The root disk is a snapshot (the cached image stays clean).
limit=$((frames * 4 + vcan_seconds + 1800))
echo "board-test: booting the board (console: $work/console.log, at most $limit s)"
"$here/qemu.sh" "$dir" "$dir/rootfs.ext4" "$work/io.ext4" boot "$limit" snapshot > "$work/console.log" 2>&1
rc=$?
phase "board (boot, dpkg, runs)"
[ $rc -eq 124 ] && { tail -n 30 "$work/console.log"; fail "the board did not power off within $limit s"; }
debugfs -R "rdump /results $work" "$work/io.ext4" > /dev/null 2>&1
[ -f "$work/results/steps.txt" ] || { tail -n 40 "$work/console.log"; fail "no results on the io disk"; }
sed 's/^/  guest /' "$work/results/steps.txt"

# ---- The x86-64 reference: the same packaged scene (its data paths pointed at the unpacked arkin-data).
ref=$work/x86
mkdir -p "$ref/root" "$ref/out"
for p in "${packages[@]}"; do dpkg-deb -x "$p" "$ref/root"; done
sed "s#/usr/share/arkin/#$ref/root/usr/share/arkin/#g" "$ref/root/etc/arkin/scene.toml" > "$ref/scene.toml"
(cd "$ref" && "$x86" run --scene "$ref/scene.toml" --lockstep --frames "$frames" --rt-priority 0 --quiet \
  --sink hash:out/hashes.txt --summary out/summary.json --frames-jsonl out/frames.jsonl --latency-png "" \
  > run.log 2>&1) || { cat "$ref/run.log"; fail "the x86-64 reference run"; }
phase "x86-64 reference"

verdict=PASS
grep -q '^board: vcan ok' "$work/results/steps.txt" || verdict=FAIL
grep -q '^board: dpkg ok' "$work/results/steps.txt" || verdict=FAIL
grep -q '^board: lockstep ok' "$work/results/steps.txt" || verdict=FAIL
echo "board-test: lockstep, aarch64 board with arkin-arm --lockstep on vcan0 vs x86-64 in-process ($frames frames):"
python3 "$src/tests/cross/compare_runs.py" --any-interface "$ref/out" "$work/results/lockstep" | sed 's/^/  /'
[ "${PIPESTATUS[0]}" -eq 0 ] || verdict=FAIL
python3 -c 'import json, sys; sys.exit(json.load(open(sys.argv[1]))["can"]["interface"] != "vcan0")' \
  "$work/results/lockstep/summary.json" 2> /dev/null || { echo "  the lockstep run did not run on vcan0"; verdict=FAIL; }
echo "board-test: arkin-arm on vcan0, the service in real time for $vcan_seconds s:"
grep '^board: \(arkin-arm\|vcan0-run\) ' "$work/results/steps.txt" | sed 's/^/  /'
grep -q '^board: vcan0-run ok' "$work/results/steps.txt" || verdict=FAIL
if [ -f "$work/results/vcan0/summary.json" ]; then
  python3 "$src/tests/firmware_like/check_loop_summary.py" "$work/results/vcan0/summary.json" --can --min-frames 10 \
    --jsonl "$work/results/vcan0/frames.jsonl" | sed 's/^/  /'
  [ "${PIPESTATUS[0]}" -eq 0 ] || verdict=FAIL
  python3 -c 'import json, sys; c = json.load(open(sys.argv[1]))["can"]; print("  can:", c["interface"], c["cycles"],
"cycles,", c["frames_received"], "frames received, final tracking error", c["final_tracking_error_rad"], "rad");
sys.exit(c["interface"] != "vcan0")' "$work/results/vcan0/summary.json" || verdict=FAIL
else
  echo "  no summary of the vcan0 run"
  verdict=FAIL
fi
phase "compare"
echo "board-test: $verdict ($((SECONDS - t_all)) s in all; outputs in $work)"
[ $verdict = PASS ]
