# Core tests (no OpenCV / apriltag): run on the host, in ASan and on aarch64 under qemu.
arkin_test(vision_codes_test SOURCES codes_test.cpp DEPS arkin::vision LABELS core)
arkin_test(vision_detector_test SOURCES detector_test.cpp DEPS arkin::vision LABELS core)
arkin_test(vision_pose_test SOURCES pose_test.cpp DEPS arkin::vision LABELS core)
arkin_test(vision_calibration_file_test SOURCES calibration_file_test.cpp DEPS arkin::vision LABELS core)
arkin_test(vision_board_test SOURCES board_test.cpp DEPS arkin::vision LABELS core)
arkin_test(vision_pattern_test SOURCES pattern_test.cpp DEPS arkin::vision LABELS core)
arkin_test(vision_synthetic_test SOURCES synthetic_test.cpp DEPS arkin::vision LABELS core)
arkin_test(vision_photo_conditions_test SOURCES photo_conditions_test.cpp DEPS arkin::vision arkin::render LABELS core)

# Host-only: regenerate the code tables from libapriltag / OpenCV and compare with the committed file.
if(ARKIN_WITH_OPENCV AND TARGET generate_code_tables)
  add_test(NAME vision_code_tables_regenerate_test
           COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:generate_code_tables>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/code_tables_regenerated.cpp
                   -DREFERENCE=${PROJECT_SOURCE_DIR}/vision/code_tables_generated.cpp
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/regenerate_code_tables.cmake)
  set_tests_properties(vision_code_tables_regenerate_test PROPERTIES LABELS "unit;host")
  arkin_test(vision_oracle_test SOURCES oracle_test.cpp DEPS arkin::vision arkin_vision_references LABELS host)
  arkin_test(vision_photo_reference_test SOURCES photo_reference_test.cpp DEPS arkin::vision arkin_vision_references
             LABELS host)
endif()

# The user-facing subcommands, end to end: write a marker PNG, detect it back (id, JSON schema, pose).
if(ARKIN_HOST_PROGRAM)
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
    PASS_REGULAR_EXPRESSION "\"markers\":\\[\\],\"decimated\":1,\"status\":\"ok\",\"capped\":false,\"rejected\":\\{\"size\":[0-9]+,")
  # Photo-sized images: a 2.4k px marker PNG is detected as it is, a 4.4k px one (19.6 Mpx, above the 3840 x 2160
  # the command detects without averaging) at half size with its corners mapped back.
  add_test(NAME vision_cli_marker_png_large COMMAND arkin marker --family tag36h11 --id 5 --size-mm 160 --dpi 300 --out ${out}/m5_large.png)
  set_tests_properties(vision_cli_marker_png_large PROPERTIES LABELS "unit;cli" FIXTURES_SETUP vision_marker_png_large)
  add_test(NAME vision_cli_detect_large_image COMMAND arkin detect --family tag36h11 --json ${out}/m5_large.png)
  set_tests_properties(vision_cli_detect_large_image PROPERTIES LABELS "unit;cli" FIXTURES_REQUIRED vision_marker_png_large
    PASS_REGULAR_EXPRESSION "\"markers\":\\[\\{\"id\":5,.*\"decimated\":1,\"status\":\"ok\",\"capped\":false")
  add_test(NAME vision_cli_marker_png_huge COMMAND arkin marker --family tag36h11 --id 6 --size-mm 300 --dpi 300 --out ${out}/m6_huge.png)
  set_tests_properties(vision_cli_marker_png_huge PROPERTIES LABELS "unit;cli" FIXTURES_SETUP vision_marker_png_huge)
  add_test(NAME vision_cli_detect_huge_image COMMAND arkin detect --family tag36h11 --json ${out}/m6_huge.png)
  set_tests_properties(vision_cli_detect_huge_image PROPERTIES LABELS "unit;cli" FIXTURES_REQUIRED vision_marker_png_huge
    PASS_REGULAR_EXPRESSION "\"markers\":\\[\\{\"id\":6,.*\"decimated\":2,\"status\":\"ok\"")
  add_test(NAME vision_cli_detect_missing_image COMMAND arkin detect --family tag36h11 /nonexistent.png)
  set_tests_properties(vision_cli_detect_missing_image PROPERTIES LABELS "unit;cli" WILL_FAIL TRUE)
  add_test(NAME vision_cli_marker_sheet_svg COMMAND arkin marker --family aruco_4x4_50 --ids 0-7 --size-mm 40 --sheet ${out}/sheet.svg)
  set_tests_properties(vision_cli_marker_sheet_svg PROPERTIES LABELS "unit;cli")
  add_test(NAME vision_cli_marker_sheet_png COMMAND arkin marker --family tag36h11 --ids 0-5 --size-mm 40 --dpi 100 --sheet ${out}/sheet.png)
  set_tests_properties(vision_cli_marker_sheet_png PROPERTIES LABELS "unit;cli")

  # ARToolKit pattern markers: the shipped .patt files are what `arkin patt` makes of their pictures; a pattern
  # marker written by `arkin marker` is found again with its pattern, orientation and confidence.
  set(patterns ${PROJECT_SOURCE_DIR}/scenes/patterns)
  foreach(p a r k)
    add_test(NAME vision_cli_patt_from_picture_${p}
             COMMAND sh -c "$<TARGET_FILE:arkin> patt --from ${patterns}/${p}.pgm --out ${out}/${p}.patt && cmp ${out}/${p}.patt ${patterns}/${p}.patt")
    set_tests_properties(vision_cli_patt_from_picture_${p} PROPERTIES LABELS "unit;cli")
  endforeach()
  add_test(NAME vision_cli_patt_check COMMAND arkin patt ${patterns}/a.patt ${patterns}/r.patt ${patterns}/k.patt)
  set_tests_properties(vision_cli_patt_check PROPERTIES LABELS "unit;cli"
    PASS_REGULAR_EXPRESSION "id 1: r, orientation unique.*r ~ k: 0\\.[0-5]")
  add_test(NAME vision_cli_patt_check_confusable COMMAND arkin patt ${patterns}/a.patt ${patterns}/a.patt)
  set_tests_properties(vision_cli_patt_check_confusable PROPERTIES LABELS "unit;cli" WILL_FAIL TRUE)
  set(patt_family patt:${patterns}/a.patt,${patterns}/r.patt,${patterns}/k.patt)
  add_test(NAME vision_cli_marker_patt_png COMMAND arkin marker --family ${patt_family} --id 2 --size-mm 60 --dpi 150 --out ${out}/k.png)
  set_tests_properties(vision_cli_marker_patt_png PROPERTIES LABELS "unit;cli" FIXTURES_SETUP vision_patt_png)
  add_test(NAME vision_cli_detect_patt_json COMMAND arkin detect --family ${patt_family} --json ${out}/k.png)
  set_tests_properties(vision_cli_detect_patt_json PROPERTIES LABELS "unit;cli" FIXTURES_REQUIRED vision_patt_png
    PASS_REGULAR_EXPRESSION "\"markers\":\\[\\{\"id\":2,\"family\":\"patt\",\"hamming\":0,\"pattern\":\"k\",\"confidence\":(1\\.0000|0\\.99[0-9]+),\"corners\":\\[\\[88\\.500,88\\.500\\],\\[442\\.500,88\\.500\\]")
  add_test(NAME vision_cli_detect_patt_missing_file COMMAND arkin detect --family patt:${out}/no_such.patt ${out}/k.png)
  set_tests_properties(vision_cli_detect_patt_missing_file PROPERTIES LABELS "unit;cli" WILL_FAIL TRUE)
  add_test(NAME vision_cli_marker_patt_sheet_svg COMMAND arkin marker --family ${patt_family} --sheet ${out}/patterns.svg)
  set_tests_properties(vision_cli_marker_patt_sheet_svg PROPERTIES LABELS "unit;cli")
endif()
