# The realtime loop: the frame pipeline on the demo scene (core: also under qemu on aarch64).
arkin_test(loop_pipeline_test SOURCES loop_pipeline_test.cpp DEPS arkin::firmware LABELS core)
target_compile_definitions(loop_pipeline_test PRIVATE ARKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The loop as a program: lockstep over 2,000 frames, real time with threads and sinks, SIGTERM, bad input.
if(ARKIN_HOST_PROGRAM)
  foreach(case lockstep-2000 patterns own-drives realtime sigterm replay other-solvers pen-pick bad-input)
    add_test(NAME arkin_loop_${case}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/loop_cli_test.sh ${case} $<TARGET_FILE:arkin> ${PROJECT_SOURCE_DIR}
                     ${CMAKE_CURRENT_BINARY_DIR}/loop_${case})
  endforeach()
  set_tests_properties(arkin_loop_realtime arkin_loop_sigterm arkin_loop_replay arkin_loop_other-solvers
                       arkin_loop_pen-pick arkin_loop_bad-input arkin_loop_own-drives PROPERTIES LABELS "unit;cli;loop")
  # 2,000 frames are slow under the sanitizers: release only (the gtest covers the realtime path there).
  set_tests_properties(arkin_loop_lockstep-2000 arkin_loop_patterns PROPERTIES LABELS "cli;loop" TIMEOUT 600)
  set_tests_properties(arkin_loop_realtime arkin_loop_sigterm PROPERTIES RUN_SERIAL TRUE)
endif()

# The live view (docs/LIVE_VIEW.md): endpoints, MJPEG, SSE against the per-frame lines, the 9th client refused,
# token and controls, allocations 0 with eight viewers; then the page in headless Chromium (DevTools protocol).
if(ARKIN_HOST_PROGRAM AND ARKIN_WITH_HTTP)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME arkin_live_view
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/live_view_test.py $<TARGET_FILE:arkin>
                   ${CMAKE_CURRENT_BINARY_DIR}/live_view)
  # 20 s in release, 86-101 s under ASan (the runs are real time, the checks per frame slower): room for a loaded host.
  set_tests_properties(arkin_live_view PROPERTIES LABELS "unit;cli;loop;live" TIMEOUT 300)
  find_program(ARKIN_CHROMIUM NAMES chromium-headless-shell chromium chromium-browser)
  if(ARKIN_CHROMIUM)
    add_test(NAME arkin_live_view_browser
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/live_view_browser_test.py
                     $<TARGET_FILE:arkin> ${ARKIN_CHROMIUM} ${CMAKE_CURRENT_BINARY_DIR}/live_view_browser)
    set_tests_properties(arkin_live_view_browser PROPERTIES LABELS "unit;cli;loop;live" TIMEOUT 120)
  else()
    message(WARNING "arkin: no chromium-headless-shell / chromium: the live view's browser test is not registered "
                    "(toolchain/bootstrap installs it)")
  endif()
endif()
