# Side-by-side: ours vs OpenCV 4.6 aruco vs libapriltag 3 on the same synthetic frames (host only).
add_executable(vision_bench vision_bench.cpp)
target_link_libraries(vision_bench PRIVATE arkin::vision arkin_vision_references arkin_project_options)
