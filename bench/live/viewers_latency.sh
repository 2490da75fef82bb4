#!/usr/bin/env bash
# The frame loop's latency with and without live-view viewers (docs/BENCHMARKS.md, "Live view"): PAIRS pairs of
# realtime demo runs of SECONDS each, alternating: the live view off, then on with VIEWERS MJPEG clients and one
# SSE client (curl) attached for the whole run. Prints each run's frame p50 / p99 / p99.9 / max.
# Usage: bench/live/viewers_latency.sh [ARKIN] [SECONDS] [PAIRS] [VIEWERS]
set -euo pipefail
arkin=${1:-build/release/bin/arkin}
seconds=${2:-20}
pairs=${3:-3}
viewers=${4:-8}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

run() {  # $1: label, $2...: extra options
  local label=$1
  shift
  "$arkin" demo --seconds "$seconds" --sink none --quiet --summary "$work/summary.json" --latency-png "$work/latency.png" "$@" \
    >"$work/run.log" 2>&1 &
  local pid=$!
  local clients=()
  if [ "$label" = viewers ]; then
    local url=""
    for _ in $(seq 1 100); do
      url=$(grep -o 'http://[0-9.:]*/' "$work/run.log" | head -1 || true)
      [ -n "$url" ] && break
      sleep 0.1
    done
    for _ in $(seq 1 "$viewers"); do
      curl -s -N "${url}stream.mjpg" -o /dev/null &
      clients+=($!)
    done
    curl -s -N "${url}events" -o /dev/null &
    clients+=($!)
  fi
  wait "$pid" || true
  for c in "${clients[@]}"; do kill "$c" 2>/dev/null || true; done
  wait 2>/dev/null || true
  python3 - "$work/summary.json" "$label" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
f = s["stages"]["frame"]
print(f"{sys.argv[2]:8s} frames {s['frames']:5d}  frame p50 {f['p50_us']:7.0f} us  p99 {f['p99_us']:7.0f} us  "
      f"p99.9 {f['p999_us']:7.0f} us  max {f['max_us']:7.0f} us  misses {s['deadline_misses']}  "
      f"allocations {s['allocations_after_freeze']}")
PY
}

for _ in $(seq 1 "$pairs"); do
  run none
  run viewers --http 127.0.0.1:0
done
