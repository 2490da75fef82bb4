# HAL unit tests: transports, CANopen / CiA 402, the gate, master + virtual arm on the loopback bus.
arkin_test(hal_can_test SOURCES can_transport_test.cpp candump_line_test.cpp DEPS arkin::hal LABELS core)
# Lockstep across a bus: the barrier ports on the loopback bus, a stream over them equal to the in-process one.
arkin_test(hal_lockstep_barrier_test SOURCES lockstep_barrier_test.cpp DEPS arkin::virtual_arm LABELS core)
arkin_test(hal_canopen_test SOURCES canopen_protocol_test.cpp cia402_test.cpp DEPS arkin::hal LABELS core)
arkin_test(hal_gate_test SOURCES command_gate_test.cpp DEPS arkin::hal LABELS core)
arkin_test(hal_master_test SOURCES master_bring_up_test.cpp master_faults_test.cpp master_safe_end_test.cpp
           master_personalities_test.cpp DEPS arkin::virtual_arm arkin::drive_setup LABELS core)
arkin_test(hal_stream_test SOURCES stream_session_test.cpp target_csv_test.cpp DEPS arkin::virtual_arm LABELS core)
arkin_test(hal_arm_profile_test SOURCES arm_profile_test.cpp DEPS arkin::virtual_arm LABELS core)
# The virtual drive frame by frame (standard-drive behaviour, segmented SDO, personalities).
arkin_test(hal_drive_test SOURCES drive_node_test.cpp drive_personality_test.cpp sdo_segmented_test.cpp DEPS arkin::virtual_arm LABELS core)
# The drive's EDS (generated, committed, read back against the drive) and the EDS reader.
arkin_test(hal_eds_test SOURCES eds_test.cpp DEPS arkin::virtual_arm LABELS core)
target_compile_definitions(hal_eds_test PRIVATE ARKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
arkin_test(hal_realtime_test SOURCES realtime_thread_test.cpp DEPS arkin::hal LABELS core)

# The subcommand end to end on the in-process bus (the arm is stepped inline after each cycle: deterministic).
if(TARGET arkin)
  add_test(NAME hal_can_stream_loopback
           COMMAND arkin can-stream --can loopback --nodes 1-6 --hold --cycles 300 --period-us 1000 --rt-priority 0)
  set_tests_properties(hal_can_stream_loopback PROPERTIES LABELS "unit;cli"
                       PASS_REGULAR_EXPRESSION "lost TPDOs 0 \\(late 0\\).*allocations after freeze 0")
  add_test(NAME hal_can_stream_needs_a_source COMMAND arkin can-stream --can loopback)
  set_tests_properties(hal_can_stream_needs_a_source PROPERTIES LABELS "unit;cli" WILL_FAIL TRUE)
  # A real arm's drives file (scaling, limits within the robot model's) against a virtual arm built from it.
  add_test(NAME hal_can_stream_drives_file
           COMMAND arkin can-stream --can loopback --drives ${PROJECT_SOURCE_DIR}/docs/examples/ur5_drives.toml
                   --robot ${PROJECT_SOURCE_DIR}/models/ur5.toml --hold --cycles 200 --rt-priority 0)
  set_tests_properties(hal_can_stream_drives_file PROPERTIES LABELS "unit;cli"
                       PASS_REGULAR_EXPRESSION "node 6 in [0-9.]+ ms.*lost TPDOs 0.*safe end: node 6: controlword 0x0006")
  # Both cores loaded (stress-ng): 20 runs, 10 at the default priority and 10 without SCHED_FIFO, no spurious safe stop.
  add_test(NAME hal_can_stream_under_load
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/can_stream_under_load.sh $<TARGET_FILE:arkin> 10)
  set_tests_properties(hal_can_stream_under_load PROPERTIES LABELS "cli;stress" RUN_SERIAL TRUE TIMEOUT 300)
  # A real bus is never driven with the demo arm's scaling.
  add_test(NAME hal_can_stream_real_bus_needs_drives COMMAND arkin can-stream --can can0 --hold)
  set_tests_properties(hal_can_stream_real_bus_needs_drives PROPERTIES LABELS "unit;cli"
                       PASS_REGULAR_EXPRESSION "can0 is a real bus: give the arm's drives with --drives FILE")
endif()

# arkin-arm --model PROFILE.toml: a bad profile is named before any CAN socket is opened.
if(TARGET arkin-arm AND NOT CMAKE_CROSSCOMPILING)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad_arm_profile.toml
       "[[joint]]\nlimits = { lower = 1.0, upper = -1.0, velocity = 2.0, acceleration = 8.0 }\n")
  add_test(NAME hal_arm_bad_profile_is_named
           COMMAND arkin-arm --can vcan0 --nodes 1 --model ${CMAKE_CURRENT_BINARY_DIR}/bad_arm_profile.toml)
  set_tests_properties(hal_arm_bad_profile_is_named PROPERTIES LABELS "unit;cli"
    PASS_REGULAR_EXPRESSION "bad_arm_profile.toml:2: joint\\[0\\].limits.upper: expected upper > lower")
  # arkin-arm --eds FILE writes exactly the committed EDS, without a CAN socket (vcan0 is not needed).
  add_test(NAME hal_arm_eds_is_the_committed_file
           COMMAND sh -c "$<TARGET_FILE:arkin-arm> --eds arkin-arm.eds && ${CMAKE_COMMAND} -E compare_files arkin-arm.eds ${PROJECT_SOURCE_DIR}/hal/virtual_arm/arkin-arm.eds")
  set_tests_properties(hal_arm_eds_is_the_committed_file PROPERTIES LABELS "unit;cli"
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  add_test(NAME hal_arm_eds_minimal_od
           COMMAND sh -c "$<TARGET_FILE:arkin-arm> --eds minimal.eds --profile minimal-od && ! grep -q '^\\[6502\\]' minimal.eds && grep -q 'personality: minimal-od' minimal.eds")
  set_tests_properties(hal_arm_eds_minimal_od PROPERTIES LABELS "unit;cli" WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # An unknown personality is named with the known ones, before any socket is opened.
  add_test(NAME hal_arm_unknown_profile_is_named COMMAND arkin-arm --can vcan0 --nodes 1-6 --profile 4-6=no-bootup,chatty)
  set_tests_properties(hal_arm_unknown_profile_is_named PROPERTIES LABELS "unit;cli"
    PASS_REGULAR_EXPRESSION "unknown personality 'chatty' \\(known: slow-transitions, .*lossy-tpdo\\)")
  add_test(NAME hal_arm_help_lists_profiles COMMAND arkin-arm --help)
  set_tests_properties(hal_arm_help_lists_profiles PROPERTIES LABELS "unit;cli"
    PASS_REGULAR_EXPRESSION "fixed-mapping-other.*minimal-od")
endif()

# libFuzzer target for the EDS reader (configure with the `fuzz` preset: clang, -DARKIN_FUZZ=ON). The reader
# is compiled into the target so coverage instrumentation reaches it; the seed corpus is the hand-written
# file plus the committed arkin-arm.eds. `ctest -L fuzz` runs it for 20 s (with leak detection).
if(ARKIN_FUZZ)
  add_executable(hal_eds_fuzz fuzz/eds_fuzz.cpp ${PROJECT_SOURCE_DIR}/hal/canopen/eds.cpp)
  target_include_directories(hal_eds_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(hal_eds_fuzz PRIVATE -Wall -Wextra -Wpedantic -Werror -g -O1
                                              -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(hal_eds_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  add_test(NAME hal_eds_fuzz
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                   sh -c "rm -rf corpus_eds && cp -r ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_eds corpus_eds && cp ${PROJECT_SOURCE_DIR}/hal/virtual_arm/arkin-arm.eds corpus_eds/ && $<TARGET_FILE:hal_eds_fuzz> -max_total_time=20 -max_len=65536 -timeout=10 -rss_limit_mb=2048 corpus_eds")
  set_tests_properties(hal_eds_fuzz PROPERTIES LABELS fuzz WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 120)
endif()

# The drives of a real arm from a file (hal/master/drive_file.hpp).
arkin_test(hal_drive_file_test SOURCES drive_file_test.cpp DEPS arkin::drive_setup LABELS core)
target_compile_definitions(hal_drive_file_test PRIVATE ARKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The live view's bounded parts: byte ring with drop-oldest per reader, client cap, token, address parsing.
arkin_test(hal_live_ring_test SOURCES live_ring_test.cpp DEPS arkin::hal_http)
if(ARKIN_WITH_HTTP)
  # The server in-process: client cap, token, stream and event order (raw sockets; no OpenCV, no loop).
  arkin_test(hal_live_view_test SOURCES live_view_test.cpp DEPS arkin::hal_http)
  set_tests_properties(hal_live_view_test PROPERTIES TIMEOUT 60)
endif()
