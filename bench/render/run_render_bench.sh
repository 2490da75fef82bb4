#!/bin/sh
# Runs the renderer benchmark for every backend, one process each (Mesa picks its driver at load time),
# pinned to one core, between two 2-second readings of how often and how long the host takes that core away
# (cpu_stall_probe). Usage: bench/render/run_render_bench.sh <build-dir> [frames] [repeat]
# (repeat: each frame drawn that many times, its fastest kept; see render_bench.cpp)
set -e
build=${1:?build directory}
frames=${2:-300}
repeat=${3:-1}
bench="$build/bench/render/render_bench"
probe="$build/bin/cpu_stall_probe"
"$probe" --seconds 2 --cpu 1 --priority 0 | sed 's/^/host before: /'
echo "backend scene triangles median_ms max_ms cpu_median_ms cpu_max_ms allocations_per_frame held_median_ms held_max_ms [work_max_over_median: ours]"
echo "(the reference line: fixed integer work timed like a frame, the host's own max over median in this run)"
taskset -c 1 "$bench" arkin --frames "$frames" --repeat "$repeat" | sed 's/^/ours(1 thread) /'
LP_NUM_THREADS=1 GALLIUM_DRIVER=llvmpipe taskset -c 1 "$bench" osmesa --frames "$frames" --repeat "$repeat" | sed 's/^/llvmpipe(LP_NUM_THREADS=1) /'
GALLIUM_DRIVER=llvmpipe "$bench" osmesa --frames "$frames" --repeat "$repeat" | sed 's/^/llvmpipe(default threads) /'
GALLIUM_DRIVER=softpipe taskset -c 1 "$bench" osmesa --frames "$frames" --repeat "$repeat" | sed 's/^/softpipe /'
"$probe" --seconds 2 --cpu 1 --priority 0 | sed 's/^/host after: /'
