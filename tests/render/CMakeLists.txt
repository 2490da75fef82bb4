# Renderer tests. Core (no OpenCV): loaders, rasterizer properties, overlays, no-heap; run on aarch64 too.
arkin_test(render_core_test
  SOURCES vrml_loader_test.cpp stl_loader_test.cpp rasterizer_test.cpp overlays_test.cpp label_layout_test.cpp
  DEPS arkin::render LABELS core)
target_compile_definitions(render_core_test PRIVATE ARKIN_RENDER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

# Host only: OpenCV as the oracle (projectPoints + fillConvexPoly silhouettes) and the golden image.
if(ARKIN_WITH_OPENCV)
  arkin_test(render_oracle_test SOURCES render_oracle_test.cpp DEPS arkin::render arkin_render_references LABELS oracle)
  target_compile_definitions(render_oracle_test PRIVATE ARKIN_RENDER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                                        ARKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# Host only: COLLADA / OBJ through assimp (units, up axis, colours, errors).
if(TARGET arkin_render_assimp)
  arkin_test(render_mesh_import_test SOURCES mesh_import_test.cpp DEPS arkin::render_assimp LABELS host)
  # The own STL reader (the board build's) against assimp's on the same files.
  arkin_test(render_stl_reference_test SOURCES stl_reference_test.cpp DEPS arkin::render_assimp LABELS host)
  target_compile_definitions(render_stl_reference_test PRIVATE ARKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Host only: Coin3D (Debian libcoin-dev, installed by toolchain/bootstrap) reads the CAD/robot-tool corpus
# in data/cad_corpus as the independent reference (triangle counts, bounding boxes).
if(NOT CMAKE_CROSSCOMPILING)
  find_package(Coin CONFIG QUIET)
endif()
if(TARGET Coin::Coin)
  arkin_test(render_coin_reference_test SOURCES coin_reference_test.cpp DEPS arkin::render Coin::Coin LABELS host)
  target_compile_definitions(render_coin_reference_test PRIVATE ARKIN_RENDER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  # Under the asan preset: Coin's own process-lifetime allocations are not ours to report.
  set_tests_properties(render_coin_reference_test PROPERTIES
                       ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/coin_lsan.supp")
elseif(NOT CMAKE_CROSSCOMPILING)
  message(STATUS "Coin3D not found (libcoin-dev; toolchain/bootstrap installs it): render_coin_reference_test skipped")
endif()

# libFuzzer targets for the VRML and STL parsers (clang: configure with -DCMAKE_CXX_COMPILER=clang++
# -DARKIN_FUZZ=ON). The loader sources are compiled into each target so coverage instrumentation reaches
# them. `ctest -L fuzz` runs each for 20 s from the seed corpus (with leak detection).
if(ARKIN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ARKIN_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++)")
  endif()
  set(render_fuzz_sources ${PROJECT_SOURCE_DIR}/render/mesh_set.cpp ${PROJECT_SOURCE_DIR}/render/polygon_triangulation.cpp
                          ${PROJECT_SOURCE_DIR}/render/primitives.cpp ${PROJECT_SOURCE_DIR}/render/vrml_loader.cpp
                          ${PROJECT_SOURCE_DIR}/render/stl_loader.cpp)
  foreach(target vrml stl vrml_robot)
    add_executable(render_${target}_fuzz fuzz/${target}_fuzz.cpp ${render_fuzz_sources})
    target_include_directories(render_${target}_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(render_${target}_fuzz PRIVATE Eigen3::Eigen)
    target_compile_options(render_${target}_fuzz PRIVATE -Wall -Wextra -Wpedantic -Werror -g -O1
                                                         -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
    target_link_options(render_${target}_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
    # The corpus is copied so the fuzzer's new inputs never land in the source tree.
    add_test(NAME render_${target}_fuzz
             COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                     sh -c "rm -rf corpus_${target} && cp -r ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_${target} corpus_${target} && $<TARGET_FILE:render_${target}_fuzz> -max_total_time=20 -max_len=65536 -timeout=10 -rss_limit_mb=2048 corpus_${target}")
    set_tests_properties(render_${target}_fuzz PROPERTIES LABELS fuzz WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 120)
  endforeach()
endif()

# `arkin render` end to end: a robot frame through FK (when the kinematics module is built), a single mesh,
# and a broken file that must fail with its position.
if(ARKIN_HOST_PROGRAM)
  set(render_cli_pose -0.0 0.210970 0.873494 0.552955 0.740131 0.306572 -0.229041)  # looks at the arm from 0.8 m
  if(TARGET arkin_kinematics)
    add_test(NAME arkin_render_seed_arm
             COMMAND arkin render --model ${PROJECT_SOURCE_DIR}/models/seed_arm.toml --q 0.3 0.5 -0.8 0.2 0.6 0
                     --pose ${render_cli_pose} --out ${CMAKE_CURRENT_BINARY_DIR}/arkin_render_seed_arm.png)
    set_tests_properties(arkin_render_seed_arm PROPERTIES LABELS "unit;cli"
                         PASS_REGULAR_EXPRESSION "wrote .*640x480, [1-9][0-9]* triangles, [1-9][0-9]* drawn, [1-9][0-9]+ pixels")
  endif()
  add_test(NAME arkin_render_mesh
           COMMAND arkin render --mesh ${CMAKE_CURRENT_SOURCE_DIR}/data/primitives.wrl --pose -0.5 0 4 1 0 0 0 --alpha 0.6
                   --out ${CMAKE_CURRENT_BINARY_DIR}/arkin_render_mesh.png)
  set_tests_properties(arkin_render_mesh PROPERTIES LABELS "unit;cli"
                       PASS_REGULAR_EXPRESSION "wrote .*, [1-9][0-9]* triangles, [1-9][0-9]* drawn, [1-9][0-9]+ pixels")
  # Units: a part in millimetres is flagged; --scale 0.001 draws it in metres with near/far from its extent;
  # a render that draws nothing says so.
  add_test(NAME arkin_render_mm_part_warns
           COMMAND arkin render --mesh ${CMAKE_CURRENT_SOURCE_DIR}/data/cad_corpus/mm_bracket.wrl --pose -0.06 -0.04 0.5 1 0 0 0
                   --out ${CMAKE_CURRENT_BINARY_DIR}/arkin_render_mm.png)
  set_tests_properties(arkin_render_mm_part_warns PROPERTIES LABELS "unit;cli"
                       PASS_REGULAR_EXPRESSION "warning: the model spans 120 m: is it in millimetres")
  add_test(NAME arkin_render_mm_part_scaled
           COMMAND arkin render --mesh ${CMAKE_CURRENT_SOURCE_DIR}/data/cad_corpus/mm_bracket.wrl --scale 0.001
                   --pose -0.06 -0.04 0.5 1 0 0 0 --out ${CMAKE_CURRENT_BINARY_DIR}/arkin_render_mm_scaled.png)
  set_tests_properties(arkin_render_mm_part_scaled PROPERTIES LABELS "unit;cli"
                       PASS_REGULAR_EXPRESSION "24 triangles, [1-9][0-9]* drawn, [1-9][0-9]+ pixels.*far 0\\.[0-9]+ m"
                       FAIL_REGULAR_EXPRESSION "warning")
  add_test(NAME arkin_render_nothing_drawn_warns
           COMMAND arkin render --mesh ${CMAKE_CURRENT_SOURCE_DIR}/data/primitives.wrl --pose 0 0 -5 1 0 0 0
                   --out ${CMAKE_CURRENT_BINARY_DIR}/arkin_render_nothing.png)
  set_tests_properties(arkin_render_nothing_drawn_warns PROPERTIES LABELS "unit;cli"
                       PASS_REGULAR_EXPRESSION "warning: nothing was drawn: 684 triangles, all outside the view")
  # An OpenHRP/choreonoid VRML robot (the corpus' PA10-like arm) as a model: info, FK, IK and render.
  if(TARGET arkin_kinematics)
    set(vrml_robot ${CMAKE_CURRENT_SOURCE_DIR}/data/cad_corpus/openhrp_pa10.wrl)
    add_test(NAME arkin_vrml_robot_info COMMAND arkin model info ${vrml_robot})
    set_tests_properties(arkin_vrml_robot_info PROPERTIES LABELS "unit;cli"
                         PASS_REGULAR_EXPRESSION "J2_link          mass 2.7 kg.*J2               revolute  J1_link -> J2_link.*dof 7")
    add_test(NAME arkin_vrml_robot_fk COMMAND arkin fk --model ${vrml_robot} 0 0 0 0 0 0 0)
    set_tests_properties(arkin_vrml_robot_fk PROPERTIES LABELS "unit;cli"
                         PASS_REGULAR_EXPRESSION "tool position_m 0.000000000 0.000000000 1.327000000")  # sum of the offsets
    add_test(NAME arkin_vrml_robot_ik
             COMMAND arkin ik --model ${vrml_robot} 0.551878144 0 1.110309261 0.825335615 0 0.564642473 0)
    set_tests_properties(arkin_vrml_robot_ik PROPERTIES LABELS "unit;cli" PASS_REGULAR_EXPRESSION "status ok")
    add_test(NAME arkin_vrml_robot_render
             COMMAND arkin render --model ${vrml_robot} --q 0 0.3 0 0.5 0 0.4 0 --pose 0 -0.7 2.2 0.7071 -0.7071 0 0
                     --out ${CMAKE_CURRENT_BINARY_DIR}/arkin_vrml_robot.png)
    set_tests_properties(arkin_vrml_robot_render PROPERTIES LABELS "unit;cli"
                         PASS_REGULAR_EXPRESSION "208 triangles, [1-9][0-9]* drawn, [1-9][0-9]+ pixels" FAIL_REGULAR_EXPRESSION "warning")
  endif()
  add_test(NAME arkin_render_truncated_file
           COMMAND arkin render --mesh ${CMAKE_CURRENT_SOURCE_DIR}/data/truncated.wrl --pose 0 0 2 1 0 0 0
                   --out ${CMAKE_CURRENT_BINARY_DIR}/never.png)
  set_tests_properties(arkin_render_truncated_file PROPERTIES LABELS "unit;cli"
                       PASS_REGULAR_EXPRESSION "truncated.wrl:8:1: unexpected end of file")
endif()
