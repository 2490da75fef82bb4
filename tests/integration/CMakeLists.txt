# SocketCAN integration tests: arkin-arm + arkin can-stream on vcan0 inside the user-mode-linux sandbox
# (toolchain/vcan-sandbox), observed by candump and python-can. Label `vcan`; one guest at a time.
if(NOT ARKIN_VCAN_TESTS OR NOT TARGET arkin OR NOT TARGET arkin-arm OR CMAKE_CROSSCOMPILING)
  return()
endif()
# can_faults.sh (arm killed / restarted, garbage, error frame, EMCY, out-of-limit trajectory) is not registered
# yet. Run by hand: VCAN_SANDBOX_MEM=1024M toolchain/vcan-sandbox tests/integration/can_faults.sh ARKIN ARM DIR
# (at 384M the guest's OOM killer takes the mlockall'ed processes once candump runs too). On the loaded host,
# steps 1, 2 and 5 pass; the garbage / error-frame and EMCY injections (steps 3, 4) reach the bus mid-stream
# but are not counted / do not stop the stream while the guest is starved (SYNC period max 55 ms, thousands
# of late TPDOs) — the loopback unit tests (hal_master_test MasterFaults.*) cover those paths meanwhile.
foreach(script can_end_to_end can_soak)
  add_test(NAME vcan_${script}
           COMMAND ${PROJECT_SOURCE_DIR}/toolchain/vcan-sandbox ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh
                   $<TARGET_FILE:arkin> $<TARGET_FILE:arkin-arm> ${CMAKE_CURRENT_BINARY_DIR}/${script})
  set_tests_properties(vcan_${script} PROPERTIES LABELS "vcan;integration" TIMEOUT 200 RESOURCE_LOCK vcan_sandbox)
endforeach()
