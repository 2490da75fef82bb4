#!/usr/bin/env bash
# make bench: every side-by-side benchmark in one go, on one core where the benchmark allows, results
# printed and kept in BUILD/bench-results.txt. Run on an idle machine: the numbers are wall-clock.
# Usage: bench/run-all.sh [BUILD_DIR]   (default build/release)
set -uo pipefail
build=${1:-build/release}
root=$(cd "$(dirname "$0")/.." && pwd)
out="$build/bench-results.txt"
core=$(( $(nproc) - 1 ))
pin=(taskset -c "$core")
command -v taskset >/dev/null || pin=()
status=0
{
  echo "arkin benchmarks, $(date -u +%Y-%m-%dT%H:%M:%SZ), $(git -C "$root" describe --tags --always --dirty 2>/dev/null)"
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'), pinned to core $core"
  run() { echo; echo "== $*"; "$@" || { echo "FAILED: $*"; status=1; }; }
  [ -x "$build/bench/kinematics/kinematics_bench" ] && run "${pin[@]}" "$build/bench/kinematics/kinematics_bench" 10000
  [ -x "$build/bench/vision/vision_bench" ] && run "${pin[@]}" "$build/bench/vision/vision_bench"
  [ -x "$build/bench/render/render_bench" ] && run sh "$root/bench/render/run_render_bench.sh" "$build"
  [ -x "$build/bin/hal_can_cycle_bench" ] && run "${pin[@]}" "$build/bin/hal_can_cycle_bench"
  [ -x "$build/bin/cpu_stall_probe" ] && run "$build/bin/cpu_stall_probe" --seconds 20 --cpu "$core"
  exit $status
} 2>&1 | tee "$out"
exit "${PIPESTATUS[0]}"
