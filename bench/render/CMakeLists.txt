# Renderer benchmark against Mesa (OSMesa: llvmpipe, softpipe). Needs the kinematics module for the robots' FK.
if(TARGET arkin_kinematics)
  find_library(ARKIN_OSMESA_LIB OSMesa REQUIRED)
  add_executable(render_bench render_bench.cpp)
  target_link_libraries(render_bench PRIVATE arkin::heap_guard arkin::render arkin::kinematics ${ARKIN_OSMESA_LIB}
                                             arkin_project_options)
  target_compile_definitions(render_bench PRIVATE ARKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Smoke runs, a few frames each, so the benchmark keeps working: ours alone with the reference line, and ours
  # with single-thread llvmpipe frame by frame.
  add_test(NAME render_bench_ours COMMAND render_bench arkin --frames 3)
  set_tests_properties(render_bench_ours PROPERTIES LABELS "bench" TIMEOUT 60
                       PASS_REGULAR_EXPRESSION "arkin dense 40000 .* 0\\.00 .*reference fixed_work 0 [0-9.]+ [0-9.]+")
  add_test(NAME render_bench_with_llvmpipe COMMAND render_bench both --frames 3 --scene seed_arm)
  set_tests_properties(render_bench_with_llvmpipe PROPERTIES LABELS "bench" TIMEOUT 60
                       ENVIRONMENT "GALLIUM_DRIVER=llvmpipe;LP_NUM_THREADS=1"
                       PASS_REGULAR_EXPRESSION "osmesa seed_arm 1128 .*speedup seed_arm [0-9.]+ held [0-9.]+")
endif()
