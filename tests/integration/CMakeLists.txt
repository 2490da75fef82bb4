# SocketCAN integration tests: arkin-arm + arkin can-stream on vcan0 inside the user-mode-linux sandbox
# (toolchain/vcan-sandbox), observed by candump and python-can. Label `vcan`; one guest at a time.
if(NOT ARKIN_VCAN_TESTS OR NOT ARKIN_HOST_PROGRAM OR NOT TARGET arkin-arm OR NOT TARGET arkin-firmware
   OR CMAKE_CROSSCOMPILING)
  return()
endif()
# can_faults: the arm killed and restarted, garbage and error frames, an EMCY, an out-of-limit trajectory.
# loop_run: `arkin run --can vcan0` drives arkin-arm; the arm follows marker 1, holds while it is covered,
# quick-stops on SIGTERM and when arkin is killed (the drives' heartbeat consumer).
# The host program drives the bus in can_end_to_end; the other scripts run the firmware build, the one a board runs,
# which starts in 0.3 s in the guest where the host program's 265 shared libraries take 2-6 s
# (firmware_like/CMakeLists.txt). loop_run, the most timing-sensitive, ran the host program too; once, on a loaded
# host, its frames stalled for seconds. The firmware build maps 6 libraries instead of 265 through hostfs.
foreach(script can_end_to_end can_soak can_faults loop_run lockstep_bus)
  set(program $<TARGET_FILE:arkin-firmware>)
  if(script STREQUAL "can_end_to_end")
    set(program $<TARGET_FILE:arkin>)
  endif()
  add_test(NAME vcan_${script}
           COMMAND ${PROJECT_SOURCE_DIR}/toolchain/vcan-sandbox ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh
                   ${program} $<TARGET_FILE:arkin-arm> ${CMAKE_CURRENT_BINARY_DIR}/${script})
  set_tests_properties(vcan_${script} PROPERTIES LABELS "vcan;integration" TIMEOUT 200 RESOURCE_LOCK vcan_sandbox)
endforeach()
set_tests_properties(vcan_loop_run PROPERTIES LABELS "vcan;integration;loop" TIMEOUT 400)
# lockstep_bus: six lockstep runs and, once, a 20 s wait for the echo of a killed arm (100 s on a busy host).
set_tests_properties(vcan_lockstep_bus PROPERTIES TIMEOUT 400)
# can_faults boots five streams in one guest: 81 s on a quiet host with the host program, 161-173 s with two busy
# loops on it, over 200 s with a build running as well.
set_tests_properties(vcan_can_faults PROPERTIES TIMEOUT 400)
# can_drives: can-stream against arkin-arm with each personality of real drives (--profile), a mapping it cannot use,
# all of them on one bus, a drives file with the EDS, SIGTERM, 20 normal ends. The six personalities share a guest.
foreach(case slow-transitions,late-mode-display,fixed-mapping,no-bootup,minimal-od,lossy-tpdo fixed-mapping-other
             mixed minimal-od-eds sigterm repeat)
  string(FIND "${case}" "," comma)
  set(name ${case})
  if(comma GREATER -1)
    set(name personalities)
  endif()
  add_test(NAME vcan_can_drives_${name}
           COMMAND ${PROJECT_SOURCE_DIR}/toolchain/vcan-sandbox ${CMAKE_CURRENT_SOURCE_DIR}/can_drives.sh
                   $<TARGET_FILE:arkin-firmware> $<TARGET_FILE:arkin-arm> ${CMAKE_CURRENT_BINARY_DIR}/can_drives_${name}
                   ${case})
  set_tests_properties(vcan_can_drives_${name} PROPERTIES LABELS "vcan;integration" TIMEOUT 200
                       RESOURCE_LOCK vcan_sandbox)
endforeach()
# A fresh build tree has no timings for ctest to order by: start the guest-bound tests (one at a time, the longest
# part of the suite) first, so the other tests fill the second slot around them instead of after them.
get_property(vcan_tests DIRECTORY PROPERTY TESTS)
foreach(t ${vcan_tests})
  set_property(TEST ${t} PROPERTY COST 1000)
endforeach()
