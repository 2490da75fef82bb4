# Side-by-side: ours vs OpenCV 4.6 aruco vs libapriltag 3 on the same synthetic frames (host only).
add_executable(vision_bench vision_bench.cpp)
target_link_libraries(vision_bench PRIVATE arkin::vision arkin_vision_references arkin_project_options)
# Debug tool: where each tag AprilTag finds and we miss is lost, per photograph condition.
add_executable(vision_detect_misses detect_misses.cpp)
target_link_libraries(vision_detect_misses PRIVATE arkin::vision arkin_vision_references arkin_project_options)
target_include_directories(vision_detect_misses PRIVATE ${PROJECT_SOURCE_DIR})
