arkin_test(firmware_core_test SOURCES scene_test.cpp telemetry_test.cpp marker_tracking_test.cpp
           demo_script_test.cpp robot_meshes_test.cpp DEPS arkin::firmware LABELS core)
target_compile_definitions(firmware_core_test PRIVATE ARKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(TARGET arkin_firmware_host)
  arkin_test(firmware_host_test SOURCES latency_plot_test.cpp DEPS arkin::firmware_host)
endif()

if(TARGET arkin)
  add_test(NAME arkin_cli_help COMMAND arkin --help)
  set_tests_properties(arkin_cli_help PROPERTIES LABELS "unit;cli" PASS_REGULAR_EXPRESSION "Subcommands:.*version")
  add_test(NAME arkin_cli_version COMMAND arkin --version)
  set_tests_properties(arkin_cli_version PROPERTIES LABELS "unit;cli" PASS_REGULAR_EXPRESSION "^arkin [0-9a-g]")
  add_test(NAME arkin_cli_unknown_subcommand COMMAND arkin no-such-command)
  set_tests_properties(arkin_cli_unknown_subcommand PROPERTIES LABELS "unit;cli" WILL_FAIL TRUE)
endif()
# The firmware build (no OpenCV) lists only the subcommands it has and names the ones it left out.
if(TARGET arkin AND NOT ARKIN_WITH_OPENCV)
  add_test(NAME arkin_firmware_help COMMAND arkin --help)
  set_tests_properties(arkin_firmware_help PROPERTIES LABELS "unit;cli;core" PASS_REGULAR_EXPRESSION "demo.*simulate"
                       FAIL_REGULAR_EXPRESSION "render|calibrate|detect|workspace")
  add_test(NAME arkin_firmware_absent_command COMMAND arkin render --model x.toml)
  set_tests_properties(arkin_firmware_absent_command PROPERTIES LABELS "unit;cli;core"
                       PASS_REGULAR_EXPRESSION "arkin: 'render' is not in this build \\(firmware build")
  add_test(NAME arkin_firmware_no_mp4 COMMAND arkin demo --frames 1 --sink mp4:out/x.mp4 --rt-priority 0 --quiet)
  set_tests_properties(arkin_firmware_no_mp4 PROPERTIES LABELS "unit;cli;core"
                       PASS_REGULAR_EXPRESSION "mp4 is not in this build")
endif()

# One file per topic (loop, interference, calibration, pen ...) registers its own tests.
# Files ending in _check.cmake are `cmake -P` scripts the tests run, not registrations.
file(GLOB ARKIN_FIRMWARE_TEST_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(FILTER ARKIN_FIRMWARE_TEST_FILES EXCLUDE REGEX "_check\\.cmake$")
foreach(test_file ${ARKIN_FIRMWARE_TEST_FILES})
  include(${test_file})
endforeach()
