# `arkin calibrate` end to end (host only: OpenCV + contrib aruco): views of a chessboard and of a ChArUco
# board rendered through a known pinhole camera with mild distortion, calibrated back by the subcommand.
if(NOT ARKIN_HOST_PROGRAM)
  return()
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs aruco)
arkin_test(calibrate_cli_test SOURCES calibrate_cli_test.cpp DEPS arkin::vision ${OpenCV_LIBS} LABELS "cli;host")
add_dependencies(calibrate_cli_test arkin)
target_compile_definitions(calibrate_cli_test PRIVATE ARKIN_EXE="$<TARGET_FILE:arkin>"
                                                      ARKIN_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/calibrate")
