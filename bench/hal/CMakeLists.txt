# CAN cycle work on the loopback bus: gate + encode + send + drain receive for 6 drives (arm stepped outside
# the timed region). No reference library exists for this; the numbers go against the 50 us budget.
add_executable(hal_can_cycle_bench can_cycle_bench.cpp)
target_link_libraries(hal_can_cycle_bench PRIVATE arkin::virtual_arm benchmark::benchmark arkin_project_options)
set_target_properties(hal_can_cycle_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# How long the machine takes a running realtime thread's CPU away, with the other CPUs idle or busy (the
# loop's frame-time tail on a VM; docs/BENCHMARKS.md, realtime loop latency).
find_package(Threads REQUIRED)
add_executable(cpu_stall_probe cpu_stall_probe.cpp)
target_link_libraries(cpu_stall_probe PRIVATE Threads::Threads arkin_project_options)
set_target_properties(cpu_stall_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The probe runs and prints its counts (a short run, no SCHED_FIFO needed); a wrong option prints the usage.
add_test(NAME cpu_stall_probe_counts COMMAND cpu_stall_probe --seconds 0.3 --cpu 0 --busy-cpu 1 --priority 0)
add_test(NAME cpu_stall_probe_usage COMMAND cpu_stall_probe --window 1)
set_tests_properties(cpu_stall_probe_counts PROPERTIES LABELS "bench" TIMEOUT 30
                     PASS_REGULAR_EXPRESSION "cpu 0 \\(no SCHED_FIFO\\), CPU 1 busy, 0\\.[0-9] s spun: gaps > 10 us [0-9]+ \\([0-9]+ per second, mean [0-9.]+ us\\), > 20 us [0-9]+, > 50 us [0-9]+.*longest [0-9.]+ ms")
set_tests_properties(cpu_stall_probe_usage PROPERTIES LABELS "bench" PASS_REGULAR_EXPRESSION "usage: cpu_stall_probe")
