# CAN cycle work on the loopback bus: gate + encode + send + drain receive for 6 drives (arm stepped outside
# the timed region). No reference library exists for this; the numbers go against the 50 us budget.
add_executable(hal_can_cycle_bench can_cycle_bench.cpp)
target_link_libraries(hal_can_cycle_bench PRIVATE arkin::virtual_arm benchmark::benchmark arkin_project_options)
set_target_properties(hal_can_cycle_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
