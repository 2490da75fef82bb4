# The vcan sandbox's own tests: real SocketCAN inside a user-mode-linux guest. They fail (never skip)
# when the guest cannot boot.
if(NOT ARKIN_VCAN_TESTS OR CMAKE_CROSSCOMPILING)
  return()
endif()

add_executable(raw_can_roundtrip raw_can_roundtrip.cpp)
target_link_libraries(raw_can_roundtrip PRIVATE arkin_project_options)

set(sandbox ${PROJECT_SOURCE_DIR}/toolchain/vcan-sandbox)
# The guest's exit status and output come back to the host.
add_test(NAME vcan_sandbox_exit_status
         COMMAND bash -c "${sandbox} bash -c 'ip link show vcan0 | grep -q UP && echo guest-says-hi && exit 7'; rc=$?; echo rc=$rc; test $rc -eq 7")
set_tests_properties(vcan_sandbox_exit_status PROPERTIES LABELS "vcan" PASS_REGULAR_EXPRESSION "guest-says-hi" TIMEOUT 120)
# A guest that cannot boot (too little memory) is a loud failure, exit 125, not a skip.
add_test(NAME vcan_sandbox_fails_loudly
         COMMAND bash -c "VCAN_SANDBOX_MEM=2M ${sandbox} true; rc=$?; echo rc=$rc; test $rc -eq 125")
set_tests_properties(vcan_sandbox_fails_loudly PROPERTIES LABELS "vcan" PASS_REGULAR_EXPRESSION "did not boot" TIMEOUT 60)
add_test(NAME vcan_cansend_candump COMMAND ${sandbox} ${CMAKE_CURRENT_SOURCE_DIR}/cansend_candump.sh)
set_tests_properties(vcan_cansend_candump PROPERTIES LABELS "vcan" PASS_REGULAR_EXPRESSION "cansend -> candump on vcan0: ok"
                     TIMEOUT 120)
add_test(NAME vcan_raw_socket_roundtrip COMMAND ${sandbox} $<TARGET_FILE:raw_can_roundtrip> vcan0)
set_tests_properties(vcan_raw_socket_roundtrip PROPERTIES LABELS "vcan" PASS_REGULAR_EXPRESSION "round trip on vcan0: ok"
                     TIMEOUT 120)
