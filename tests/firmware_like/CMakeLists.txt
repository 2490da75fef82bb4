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

# One file per topic (loop, interference, calibration, pen ...) registers its own tests.
# Files ending in _check.cmake are `cmake -P` scripts the tests run, not registrations.
file(GLOB ARKIN_FIRMWARE_TEST_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(FILTER ARKIN_FIRMWARE_TEST_FILES EXCLUDE REGEX "_check\\.cmake$")
foreach(test_file ${ARKIN_FIRMWARE_TEST_FILES})
  include(${test_file})
endforeach()
