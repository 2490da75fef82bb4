# The tracked pen: pivot calibration, stillness, frame picking, scene write-back — core, also on aarch64.
arkin_test(firmware_pen_test SOURCES pen_test.cpp DEPS arkin::pen LABELS core)
arkin_test(firmware_pen_scene_test SOURCES pen_scene_test.cpp DEPS arkin::firmware LABELS core)

# End to end through the arkin program (host): pivot calibration and frame picking on the synthetic pen world,
# written into a copy of scenes/pen_demo.toml, checked against its ground truth; refusals; boards.
if(NOT ARKIN_HOST_PROGRAM)
  return()
endif()
set(pen_out ${CMAKE_CURRENT_BINARY_DIR}/pen)
file(MAKE_DIRECTORY ${pen_out})
set(pen_scene ${pen_out}/pen_demo.toml)
set(pen_board ${PROJECT_SOURCE_DIR}/scenes/boards/grid_4x2.toml)
function(pen_cli_test name)
  cmake_parse_arguments(ARG "" "PASS;SETUP;REQUIRES" "COMMAND" ${ARGN})
  add_test(NAME ${name} COMMAND ${ARG_COMMAND})
  set_tests_properties(${name} PROPERTIES LABELS "unit;cli" PASS_REGULAR_EXPRESSION "${ARG_PASS}")
  if(ARG_SETUP)
    set_tests_properties(${name} PROPERTIES FIXTURES_SETUP ${ARG_SETUP})
  endif()
  if(ARG_REQUIRES)
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED "${ARG_REQUIRES}")
  endif()
endfunction()

add_test(NAME pen_cli_scene_copy COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/scenes/pen_demo.toml ${pen_scene})
set_tests_properties(pen_cli_scene_copy PROPERTIES LABELS "unit;cli" FIXTURES_SETUP pen_scene)
pen_cli_test(pen_cli_pick_needs_calibration PASS "has no \\[pen\\] table: run arkin pen calibrate first"
  COMMAND arkin pen pick-frame --scene ${PROJECT_SOURCE_DIR}/scenes/pen_demo.toml --name flange --synthetic)
pen_cli_test(pen_cli_calibrate_synthetic SETUP pen_calibrated REQUIRES pen_scene
  PASS "synthetic truth: tip error 0\\.[0-9]+ mm\n  wrote \\[pen\\]"
  COMMAND arkin pen calibrate --scene ${pen_scene} --marker 5 --synthetic --fps 10)
pen_cli_test(pen_cli_pick_frame_synthetic SETUP pen_picked REQUIRES pen_calibrated
  PASS "position error [01]\\.[0-9]+ mm, orientation error 0\\.[0-4][0-9]* deg\n  wrote \\[\\[frames\\]\\] \"flange\""
  COMMAND arkin pen pick-frame --scene ${pen_scene} --name flange --synthetic --fps 15)
pen_cli_test(registration_cli_check_frame REQUIRES pen_picked
  PASS "frame \"flange\" \\(marker 0\\) vs the synthetic pen world's true frame: position error [01]\\.[0-9]+ mm"
  COMMAND arkin registration check --scene ${pen_scene} --frame flange --max-mm 2 --max-deg 0.5)
# The live view: PNG frames with the tip, the picked points and, last, the picked axes.
file(MAKE_DIRECTORY ${pen_out}/view)
pen_cli_test(pen_cli_pick_live_view SETUP pen_view REQUIRES pen_calibrated PASS "synthetic truth: position error"
  COMMAND arkin pen pick-frame --scene ${pen_scene} --name view --synthetic --fps 15 --dry-run --out-frames ${pen_out}/view)
pen_cli_test(pen_cli_pick_live_view_written REQUIRES pen_view PASS "pick_final.png"
  COMMAND ${CMAKE_COMMAND} -E md5sum ${pen_out}/view/pick_00000.png ${pen_out}/view/pick_final.png)
foreach(variant collinear too-close wrong-side)
  string(REPLACE "-" " " words ${variant})
  if(variant STREQUAL "wrong-side")
    set(words "wrong handedness")
  endif()
  pen_cli_test(pen_cli_pick_refuses_${variant} REQUIRES pen_calibrated PASS "refused: [^\n]*${words}"
    COMMAND arkin pen pick-frame --scene ${pen_scene} --name bad --synthetic --fps 15 --variant ${variant})
endforeach()
# Recorded poses of a pen held still (no pivoting): refused, the system is badly conditioned.
set(still_csv "# t_s, tx, ty, tz, qw, qx, qy, qz\n")
foreach(i RANGE 59)
  string(APPEND still_csv "${i}, 0.02, -0.01, 0.45, 0.9, 0.3, 0.2, 0.245\n")
endforeach()
file(WRITE ${pen_out}/still_poses.csv "${still_csv}")
pen_cli_test(pen_cli_calibrate_refuses_no_rotation REQUIRES pen_scene PASS "refused: [^\n]*did not rotate enough"
  COMMAND arkin pen calibrate --scene ${pen_scene} --marker 5 --poses ${pen_out}/still_poses.csv --dry-run)
file(WRITE ${pen_out}/bad_poses.csv "0, 0.1, 0.2\n")
pen_cli_test(pen_cli_calibrate_bad_csv PASS "bad_poses.csv:1: expected t_s, tx, ty, tz, qw, qx, qy, qz"
  COMMAND arkin pen calibrate --scene ${PROJECT_SOURCE_DIR}/scenes/pen_demo.toml --marker 5 --poses ${pen_out}/bad_poses.csv)

# Boards: list, printable sheet, pose with half the markers hidden and with a misplaced marker, bad files.
pen_cli_test(board_cli_list PASS "board [^\n]*grid_4x2.toml: tag36h11, 8 markers\n  id 10 side 0.0400 m"
  COMMAND arkin marker --board ${pen_board})
pen_cli_test(board_cli_sheet PASS "^$" COMMAND arkin marker --board ${pen_board} --sheet ${pen_out}/board.svg)
pen_cli_test(board_cli_half_hidden SETUP board_frame
  PASS "4 hidden per frame; 20 of 20 synthetic frames solved\n  position error mean 0\\.[0-9]+ mm, max 0\\.[0-9]+ mm; orientation error mean 0\\.[0-9]+ deg, max 0\\.[0-2][0-9]* deg"
  COMMAND arkin registration check --board ${pen_board} --frames 20 --hide 0.5 --max-mm 1 --max-deg 0.3
          --save-frame ${pen_out}/board_frame.png)
pen_cli_test(board_cli_misplaced_marker PASS "misplaced marker 13 rejected in 12 of 12 frames"
  COMMAND arkin registration check --board ${pen_board} --frames 12 --misplace 13 --max-mm 1 --max-deg 0.3)
file(WRITE ${pen_out}/cam640.yaml "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [600, 0, 319.5, 0, 600, 239.5, 0, 0, 1]\n")
pen_cli_test(board_cli_pose_in_image REQUIRES board_frame PASS "board_frame.png: T_cam_board t = \\([^)]*\\) m q = \\([^)]*\\), rms 0\\.[0-9]+ px, used 4 "
  COMMAND arkin marker --board ${pen_board} --calib ${pen_out}/cam640.yaml ${pen_out}/board_frame.png)
file(WRITE ${pen_out}/bad_board.toml "family = \"tag36h11\"\nside_m = 0.04\n[[markers]]\nid = 3\n[[markers]]\nid = 3\n")
pen_cli_test(board_cli_bad_file PASS "bad_board.toml:6: markers\\[1\\]\\.id: marker id 3 is on the board twice"
  COMMAND arkin marker --board ${pen_out}/bad_board.toml)
# The pen through a camera source: recorded synthetic frames replayed through OpenCV give the same results.
add_test(NAME pen_cli_camera_source
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pen_camera_cli_test.sh $<TARGET_FILE:arkin> ${PROJECT_SOURCE_DIR}
                 ${pen_out}/camera)
set_tests_properties(pen_cli_camera_source PROPERTIES LABELS "unit;cli")
