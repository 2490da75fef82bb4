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
