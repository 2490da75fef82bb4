# Every input checked and every output proved writable before the first frame: one table of command-line rows
# (io_rows/run_rows.py: arguments, exit code, the message's key words, files left or not left behind).
if(ARKIN_HOST_PROGRAM)
  add_test(NAME arkin_io_rows
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/io_rows/run_rows.py $<TARGET_FILE:arkin> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/io_rows)
  set_tests_properties(arkin_io_rows PROPERTIES LABELS "unit;cli" TIMEOUT 600)
endif()
