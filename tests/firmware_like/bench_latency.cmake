# `arkin bench latency`: a few frames with and without stress-ng, the output's fields,
# the messages when stress-ng / cyclictest are missing. Needs stress-ng and cyclictest (rt-tests) installed.
# Release build only (not `unit`): real-time runs under a sanitizer measure the sanitizer.
if(ARKIN_HOST_PROGRAM)
  foreach(case no-load load missing-tools)
    add_test(NAME arkin_bench_latency_${case}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_latency_cli_test.sh ${case} $<TARGET_FILE:arkin>
                     ${CMAKE_CURRENT_BINARY_DIR}/bench_latency_${case})
  endforeach()
  set_tests_properties(arkin_bench_latency_no-load arkin_bench_latency_load arkin_bench_latency_missing-tools
                       PROPERTIES LABELS "cli;bench" TIMEOUT 120)
  # Real time and stress-ng: not next to other timing-sensitive tests.
  set_tests_properties(arkin_bench_latency_no-load arkin_bench_latency_load PROPERTIES RUN_SERIAL TRUE)
endif()
