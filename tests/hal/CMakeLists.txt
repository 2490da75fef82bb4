# HAL unit tests: transports, CANopen / CiA 402, the gate, master + virtual arm on the loopback bus.
arkin_test(hal_can_test SOURCES can_transport_test.cpp candump_line_test.cpp DEPS arkin::hal LABELS core)
arkin_test(hal_canopen_test SOURCES canopen_protocol_test.cpp cia402_test.cpp DEPS arkin::hal LABELS core)
arkin_test(hal_gate_test SOURCES command_gate_test.cpp DEPS arkin::hal LABELS core)
arkin_test(hal_master_test SOURCES master_bring_up_test.cpp master_faults_test.cpp DEPS arkin::virtual_arm LABELS core)
arkin_test(hal_stream_test SOURCES stream_session_test.cpp target_csv_test.cpp DEPS arkin::virtual_arm LABELS core)
arkin_test(hal_arm_profile_test SOURCES arm_profile_test.cpp DEPS arkin::virtual_arm LABELS core)
# The virtual drive frame by frame (standard-drive behaviour, segmented SDO, personalities).
arkin_test(hal_drive_test SOURCES drive_node_test.cpp drive_personality_test.cpp sdo_segmented_test.cpp DEPS arkin::virtual_arm LABELS core)
arkin_test(hal_realtime_test SOURCES realtime_thread_test.cpp DEPS arkin::hal LABELS core)

# The subcommand end to end on the in-process bus (the arm is stepped inline after each cycle: deterministic).
if(TARGET arkin)
  add_test(NAME hal_can_stream_loopback
           COMMAND arkin can-stream --can loopback --nodes 1-6 --hold --cycles 300 --period-us 1000 --rt-priority 0)
  set_tests_properties(hal_can_stream_loopback PROPERTIES LABELS "unit;cli"
                       PASS_REGULAR_EXPRESSION "lost TPDOs 0 \\(late 0\\).*allocations after freeze 0")
  add_test(NAME hal_can_stream_needs_a_source COMMAND arkin can-stream --can loopback)
  set_tests_properties(hal_can_stream_needs_a_source PROPERTIES LABELS "unit;cli" WILL_FAIL TRUE)
endif()

# arkin-arm --model PROFILE.toml: a bad profile is named before any CAN socket is opened.
if(TARGET arkin-arm AND NOT CMAKE_CROSSCOMPILING)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad_arm_profile.toml
       "[[joint]]\nlimits = { lower = 1.0, upper = -1.0, velocity = 2.0, acceleration = 8.0 }\n")
  add_test(NAME hal_arm_bad_profile_is_named
           COMMAND arkin-arm --can vcan0 --nodes 1 --model ${CMAKE_CURRENT_BINARY_DIR}/bad_arm_profile.toml)
  set_tests_properties(hal_arm_bad_profile_is_named PROPERTIES LABELS "unit;cli"
    PASS_REGULAR_EXPRESSION "bad_arm_profile.toml:2: joint\\[0\\].limits.upper: expected upper > lower")
endif()
