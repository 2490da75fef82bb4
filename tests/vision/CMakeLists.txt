# Core tests (no OpenCV / apriltag): run on the host, in ASan and on aarch64 under qemu.
arkin_test(vision_codes_test SOURCES codes_test.cpp DEPS arkin::vision LABELS core)
arkin_test(vision_detector_test SOURCES detector_test.cpp DEPS arkin::vision LABELS core)
arkin_test(vision_pose_test SOURCES pose_test.cpp DEPS arkin::vision LABELS core)
arkin_test(vision_calibration_file_test SOURCES calibration_file_test.cpp DEPS arkin::vision LABELS core)
arkin_test(vision_board_test SOURCES board_test.cpp DEPS arkin::vision LABELS core)

# Host-only: regenerate the code tables from libapriltag / OpenCV and compare with the committed file.
if(ARKIN_WITH_OPENCV AND TARGET generate_code_tables)
  add_test(NAME vision_code_tables_regenerate_test
           COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:generate_code_tables>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/code_tables_regenerated.cpp
                   -DREFERENCE=${PROJECT_SOURCE_DIR}/vision/code_tables_generated.cpp
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/regenerate_code_tables.cmake)
  set_tests_properties(vision_code_tables_regenerate_test PROPERTIES LABELS "unit;host")
  arkin_test(vision_oracle_test SOURCES oracle_test.cpp DEPS arkin::vision arkin_vision_references LABELS host)
endif()

# The user-facing subcommands, end to end: write a marker PNG, detect it back (id, JSON schema, pose).
if(TARGET arkin)
  set(out ${CMAKE_CURRENT_BINARY_DIR})
  add_test(NAME vision_cli_marker_png COMMAND arkin marker --family tag36h11 --id 3 --size-mm 50 --dpi 200 --out ${out}/m3.png)
  set_tests_properties(vision_cli_marker_png PROPERTIES LABELS "unit;cli" FIXTURES_SETUP vision_marker_png)
  add_test(NAME vision_cli_detect_json COMMAND arkin detect --family tag36h11 --json ${out}/m3.png)
  set_tests_properties(vision_cli_detect_json PROPERTIES LABELS "unit;cli" FIXTURES_REQUIRED vision_marker_png
    PASS_REGULAR_EXPRESSION "^\\{\"image\":\"[^\"]*m3.png\",\"width\":492,\"height\":492,\"ms\":[0-9.]+,\"markers\":\\[\\{\"id\":3,\"family\":\"tag36h11\",\"hamming\":0,\"corners\":\\[\\[4[89]\\.[0-9]+,4[89]\\.[0-9]+\\],")
  file(WRITE ${out}/cam492.yaml "image_width: 492\nimage_height: 492\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [500, 0, 245.5, 0, 500, 245.5, 0, 0, 1]\n")
  add_test(NAME vision_cli_detect_pose COMMAND arkin detect --family tag36h11 --calib ${out}/cam492.yaml --marker-size 0.05 --json ${out}/m3.png)
  set_tests_properties(vision_cli_detect_pose PROPERTIES LABELS "unit;cli" FIXTURES_REQUIRED vision_marker_png
    PASS_REGULAR_EXPRESSION "\"pose\":\\{\"t\":\\[-?0\\.000[0-9]+,-?0\\.000[0-9]+,0\\.0634[0-9]+\\],\"q\":\\[-?0\\.00[0-9]+,-?1\\.000000,")
  add_test(NAME vision_cli_detect_wrong_family COMMAND arkin detect --family tag25h9 --json ${out}/m3.png)
  set_tests_properties(vision_cli_detect_wrong_family PROPERTIES LABELS "unit;cli" FIXTURES_REQUIRED vision_marker_png
    PASS_REGULAR_EXPRESSION "\"markers\":\\[\\]\\}")
  add_test(NAME vision_cli_detect_missing_image COMMAND arkin detect --family tag36h11 /nonexistent.png)
  set_tests_properties(vision_cli_detect_missing_image PROPERTIES LABELS "unit;cli" WILL_FAIL TRUE)
  add_test(NAME vision_cli_marker_sheet_svg COMMAND arkin marker --family aruco_4x4_50 --ids 0-7 --size-mm 40 --sheet ${out}/sheet.svg)
  set_tests_properties(vision_cli_marker_sheet_svg PROPERTIES LABELS "unit;cli")
  add_test(NAME vision_cli_marker_sheet_png COMMAND arkin marker --family tag36h11 --ids 0-5 --size-mm 40 --dpi 100 --sheet ${out}/sheet.png)
  set_tests_properties(vision_cli_marker_sheet_png PROPERTIES LABELS "unit;cli")
endif()
