# ctest driver: runs stage_work under callgrind (collection off except inside each measured call, one dump per
# case) into OUT, then stage_work_check against BOUNDS.
#   cmake -DVALGRIND=... -DSTAGE_WORK=... -DCHECK=... -DBOUNDS=... -DSOURCE_DIR=... -DOUT=... [-DARGS=a;b]
#         [-DEXPECT_FAILURE=text] -P run_under_callgrind.cmake
# EXPECT_FAILURE: the check must fail and print `text` (a test of the check itself).
foreach(var VALGRIND STAGE_WORK CHECK BOUNDS SOURCE_DIR OUT)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_under_callgrind.cmake: -D${var}=... missing")
  endif()
endforeach()
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
execute_process(
  COMMAND ${VALGRIND} --tool=callgrind --collect-atstart=no --instr-atstart=no
          --callgrind-out-file=${OUT}/callgrind.out ${STAGE_WORK} --source-dir ${SOURCE_DIR} ${ARGS}
  RESULT_VARIABLE run_result OUTPUT_VARIABLE run_output ERROR_VARIABLE run_errors)
message("${run_output}")
if(NOT run_result EQUAL 0)
  message(FATAL_ERROR "stage_work under callgrind failed (${run_result}):\n${run_errors}")
endif()
execute_process(COMMAND ${CHECK} ${BOUNDS} ${OUT} RESULT_VARIABLE check_result OUTPUT_VARIABLE check_output
                ERROR_VARIABLE check_errors)
message("${check_output}${check_errors}")
if(DEFINED EXPECT_FAILURE)
  string(FIND "${check_output}" "${EXPECT_FAILURE}" found)
  if(check_result EQUAL 0 OR found EQUAL -1)
    message(FATAL_ERROR "expected the check to fail with \"${EXPECT_FAILURE}\" (exit ${check_result})")
  endif()
  message("the check failed as expected: ${EXPECT_FAILURE}")
elseif(NOT check_result EQUAL 0)
  message(FATAL_ERROR "instruction bounds exceeded (see FAIL lines above; bounds: ${BOUNDS})")
endif()
