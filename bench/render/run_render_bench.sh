#!/bin/sh
# Runs the renderer benchmark: ours alone (with the host's reference line), then ours and llvmpipe frame by frame
# in one process (single-thread llvmpipe pinned to one core with ours; llvmpipe with its default threads unpinned),
# then softpipe alone; between two 2-second readings of how often and how long the host takes the core away
# (cpu_stall_probe). Mesa picks its driver at load time, so each Mesa configuration is its own process.
# Usage: bench/render/run_render_bench.sh <build-dir> [frames] [repeat]
# (repeat: each frame drawn that many times, its fastest kept; see render_bench.cpp)
set -e
build=${1:?build directory}
frames=${2:-300}
repeat=${3:-1}
bench="$build/bench/render/render_bench"
probe="$build/bin/cpu_stall_probe"
"$probe" --seconds 2 --cpu 1 --priority 0 | sed 's/^/host before: /'
echo "backend scene triangles median_ms max_ms cpu_median_ms cpu_max_ms allocations_per_frame held_median_ms held_max_ms"
echo "(reference: fixed integer work timed like a frame, the host's own max over median in this run;"
echo " speedup: llvmpipe's median over ours, drawn frame by frame in the same process, animated and held)"
taskset -c 1 "$bench" arkin --frames "$frames" --repeat "$repeat" | sed 's/^/ours(1 thread) /'
LP_NUM_THREADS=1 GALLIUM_DRIVER=llvmpipe taskset -c 1 "$bench" both --frames "$frames" --repeat "$repeat" | sed 's/^/with llvmpipe(LP_NUM_THREADS=1) /'
GALLIUM_DRIVER=llvmpipe "$bench" both --frames "$frames" --repeat "$repeat" | sed 's/^/with llvmpipe(default threads) /'
GALLIUM_DRIVER=softpipe taskset -c 1 "$bench" osmesa --frames "$frames" --repeat "$repeat" | sed 's/^/softpipe /'
"$probe" --seconds 2 --cpu 1 --priority 0 | sed 's/^/host after: /'
