# Renderer benchmark against Mesa (OSMesa: llvmpipe, softpipe). Needs the kinematics module for the robots' FK.
if(TARGET arkin_kinematics)
  find_library(ARKIN_OSMESA_LIB OSMesa REQUIRED)
  add_executable(render_bench render_bench.cpp)
  target_link_libraries(render_bench PRIVATE arkin::heap_guard arkin::render arkin::kinematics ${ARKIN_OSMESA_LIB}
                                             arkin_project_options)
  target_compile_definitions(render_bench PRIVATE ARKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
