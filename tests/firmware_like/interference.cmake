# Scene obstacles through to the interference check (core: no OpenCV, runs on aarch64 too).
if(TARGET arkin_firmware)
  arkin_test(firmware_interference_test SOURCES interference_scene_test.cpp DEPS arkin::firmware LABELS core)
endif()

# `arkin workspace`: the printed reach of the seed arm against its geometry, the PNG, bad input (a clear
# message and a non-zero exit: the shell prints "exit-nonzero" only when arkin failed).
if(NOT ARKIN_HOST_PROGRAM)
  return()
endif()
set(models ${PROJECT_SOURCE_DIR}/models)

add_test(NAME arkin_workspace_seed_arm_envelope
         COMMAND ${CMAKE_COMMAND} -DARKIN=$<TARGET_FILE:arkin> -DMODEL=${models}/seed_arm.toml
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/workspace_seed_arm.png
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_checks/workspace_envelope_check.cmake)
set_tests_properties(arkin_workspace_seed_arm_envelope PROPERTIES LABELS "unit;cli")

add_test(NAME arkin_workspace_unknown_model
         COMMAND sh -c "$<TARGET_FILE:arkin> workspace --model ${models}/no_such.toml 2>&1 || echo exit-nonzero")
set_tests_properties(arkin_workspace_unknown_model PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "arkin workspace: [^\n]*no_such.toml: cannot open file\n+exit-nonzero")

add_test(NAME arkin_workspace_rejects_non_positive_samples
         COMMAND sh -c "$<TARGET_FILE:arkin> workspace --model ${models}/seed_arm.toml --samples 0 2>&1 || echo exit-nonzero")
set_tests_properties(arkin_workspace_rejects_non_positive_samples PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "arkin workspace: --samples must be a positive count, got 0\nexit-nonzero")

# An explicit camera pose (T_cam_base: the base 2 m straight ahead, looking along its z axis).
add_test(NAME arkin_workspace_explicit_pose
         COMMAND arkin workspace --model ${models}/seed_arm.toml --samples 50 --pose 0 0 2 1 0 0 0
                 --out ${CMAKE_CURRENT_BINARY_DIR}/workspace_pose.png)
set_tests_properties(arkin_workspace_explicit_pose PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION "radial_m min [0-9.]+ max [0-9.]+.*wrote [^\n]*workspace_pose.png: 640x480, [1-9][0-9]* of 50 envelope points in view")
