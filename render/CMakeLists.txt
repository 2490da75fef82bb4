# Software renderer: VRML97/STL loading at start-up, camera-registered fixed-point rasterizer, overlays.
# Realtime core: base + Eigen only (no OpenCV), so it cross-builds for the board.
arkin_module(render
  SOURCES
    mesh_set.cpp
    polygon_triangulation.cpp
    primitives.cpp
    vrml_loader.cpp
    stl_loader.cpp
    scene_extent.cpp
    render_camera.cpp
    raster_target.cpp
    rasterizer.cpp
    line_drawing.cpp
    bitmap_font.cpp
    overlays.cpp
    label_layout.cpp
  DEPS arkin::base)
# The per-frame files run their pixel loops with -O3 in optimised builds (as vision's per-frame stages do).
set_source_files_properties(raster_target.cpp rasterizer.cpp line_drawing.cpp overlays.cpp
                            PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release,RelWithDebInfo>:-O3>")

# Host only: OpenCV (PNG in/out for `arkin render`, the oracle tests) and OSMesa (the benchmark's reference).
# Debian's OpenCV ships no CMake package: one interface target, system includes so its headers pass -Werror.
if(ARKIN_WITH_OPENCV)
  find_path(ARKIN_RENDER_OPENCV_INCLUDE opencv2/core.hpp PATHS /usr/include/opencv4 REQUIRED)
  add_library(arkin_render_references INTERFACE)
  target_include_directories(arkin_render_references SYSTEM INTERFACE ${ARKIN_RENDER_OPENCV_INCLUDE})
  foreach(lib opencv_imgcodecs opencv_calib3d opencv_imgproc opencv_core)
    find_library(ARKIN_RENDER_LIB_${lib} ${lib} REQUIRED)
    target_link_libraries(arkin_render_references INTERFACE ${ARKIN_RENDER_LIB_${lib}})
  endforeach()
  # firmware_like/commands/render.cpp writes PNGs through OpenCV, but the arkin executable's link list
  # (firmware_like/CMakeLists.txt) is not ours: link the references once the executable exists.
  function(arkin_render_link_command)
    if(TARGET arkin)
      target_link_libraries(arkin PRIVATE arkin_render_references)
    endif()
  endfunction()
  cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL arkin_render_link_command)

  # Mesh files beyond VRML97/STL (COLLADA, OBJ: what URDFs carry), read at start-up through assimp. Host only,
  # like OpenCV and urdfdom: the realtime core and the cross builds stay Eigen + libc.
  find_package(assimp REQUIRED)
  arkin_module(render_assimp SOURCES mesh_import.cpp DEPS arkin::render assimp::assimp)
endif()
