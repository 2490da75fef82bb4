#!/usr/bin/env bash
# Runs N lockstep demo frames with two arkin programs (the second may be another architecture: it is then run under
# qemu-user) and compares their frame hashes, frame lines and summaries (compare_runs.py). Prints the footprint of
# each: binary size, NEEDED shared libraries, peak resident memory and the time from start to the first frame.
# Usage: compare_runs.sh ARKIN_A ARKIN_B FRAMES WORK_DIR
set -uo pipefail
a=$1 b=$2 frames=$3 work=$4
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work" || exit 1
emulator_for() {
  case "$(readelf -h "$1" | sed -n 's/^ *Machine: *//p')" in
    *AArch64*) echo "qemu-aarch64-static -L /usr/aarch64-linux-gnu" ;;
    *ARM*) echo "qemu-arm-static -L /usr/arm-linux-gnueabihf" ;;
    *) echo "" ;;
  esac
}
run() {  # run PROGRAM FOLDER
  local prog=$1 dir=$2 emu
  emu=$(emulator_for "$prog")
  mkdir -p "$dir" && cd "$dir" || return 1
  # shellcheck disable=SC2086
  /usr/bin/time -v $emu "$prog" demo --lockstep --frames "$frames" --rt-priority 0 --quiet --sink hash:out/hashes.txt \
    --summary out/summary.json --frames-jsonl out/frames.jsonl --latency-png "" > run.log 2> time.log
  local rc=$?
  # The first frame: the time the first hash line appears, measured in a second run that stops after one frame.
  local t0 t1
  t0=$(date +%s%N)
  # shellcheck disable=SC2086
  $emu "$prog" demo --lockstep --frames 1 --rt-priority 0 --quiet --sink none --summary first/summary.json > first.log 2>&1
  t1=$(date +%s%N)
  printf '%s: %s bytes, %s NEEDED, peak RSS %s kB, 1-frame run %d ms%s\n' "$(basename "$(dirname "$(dirname "$prog")")")" \
    "$(stat -c %s "$prog")" "$(readelf -d "$prog" | grep -c NEEDED)" \
    "$(sed -n 's/.*Maximum resident set size (kbytes): //p' time.log)" $(((t1 - t0) / 1000000)) \
    "${emu:+ (under ${emu%% *})}"
  cd - > /dev/null || return 1
  return $rc
}
run "$(realpath "$a")" "$work/a" || { echo "run A failed"; cat "$work/a/run.log" "$work/a/time.log"; exit 1; }
run "$(realpath "$b")" "$work/b" || { echo "run B failed"; cat "$work/b/run.log" "$work/b/time.log"; exit 1; }
python3 "$here/compare_runs.py" "$work/a/out" "$work/b/out"
