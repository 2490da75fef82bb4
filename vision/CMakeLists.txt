# vision: marker detection and pose. Realtime core: base + Eigen only (no OpenCV), also for aarch64.
arkin_module(vision
  SOURCES families.cpp code_tables_generated.cpp synthetic.cpp
          threshold.cpp segmentation.cpp quads.cpp refine.cpp decode.cpp detect.cpp pose_ippe.cpp calibration_file.cpp
          point_pose_refine.cpp board_pose.cpp board_file.cpp pattern.cpp pattern_file.cpp
  DEPS arkin::base arkin::config)
# The per-pixel stages are written to auto-vectorise; -O3 lets GCC do it in optimised builds.
# (Per-frame files only: GCC 12's -O3 raises false -Wrestrict errors in std::string code of the start-up loader.)
set_source_files_properties(synthetic.cpp threshold.cpp segmentation.cpp quads.cpp refine.cpp decode.cpp detect.cpp
                            pattern.cpp PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release,RelWithDebInfo>:-O3>")

# Host-only: the generator of code_tables_generated.cpp (libapriltag + OpenCV aruco are its inputs).
if(ARKIN_WITH_OPENCV)
  # Debian's OpenCV ships no CMake package here: one interface target for the vision references (system
  # include so OpenCV's own headers do not trip -Werror), shared by the generator, oracle tests, bench, commands.
  find_path(ARKIN_OPENCV_INCLUDE opencv2/aruco.hpp PATHS /usr/include/opencv4 REQUIRED)
  add_library(arkin_vision_references INTERFACE)
  target_include_directories(arkin_vision_references SYSTEM INTERFACE ${ARKIN_OPENCV_INCLUDE})
  foreach(lib opencv_aruco opencv_calib3d opencv_imgcodecs opencv_imgproc opencv_core apriltag)
    find_library(ARKIN_LIB_${lib} ${lib} REQUIRED)
    target_link_libraries(arkin_vision_references INTERFACE ${ARKIN_LIB_${lib}})
  endforeach()
  add_executable(generate_code_tables tools/generate_code_tables.cpp)
  target_link_libraries(generate_code_tables PRIVATE arkin_vision_references arkin_project_options)
endif()
