# Bounded work per stage: instruction counts of each pipeline stage under callgrind, for
# typical and adversarial inputs, checked against tests/firmware_like/stage_work/bounds.toml
# (docs/WORST_CASE.md). Host only: valgrind does not mix with the sanitizers, and cross builds have no valgrind.
if(CMAKE_CROSSCOMPILING OR NOT TARGET arkin_firmware OR NOT TARGET arkin_vision OR NOT TARGET arkin_kinematics
   OR NOT TARGET arkin_render)
  return()
endif()
set(ARKIN_STAGE_WORK_DIR ${CMAKE_CURRENT_SOURCE_DIR}/stage_work)

# The dump parser and bounds check: plain C++, unit-tested in every host build (asan included).
add_library(arkin_stage_work_bounds STATIC ${ARKIN_STAGE_WORK_DIR}/callgrind_dump.cpp
                                           ${ARKIN_STAGE_WORK_DIR}/work_bounds.cpp)
target_include_directories(arkin_stage_work_bounds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(arkin_stage_work_bounds PUBLIC arkin::config PRIVATE arkin_project_options)
target_link_options(arkin_stage_work_bounds INTERFACE
                    $<TARGET_PROPERTY:arkin_project_options,INTERFACE_LINK_OPTIONS>)
arkin_test(stage_work_bounds_test SOURCES ${ARKIN_STAGE_WORK_DIR}/work_bounds_test.cpp
           DEPS arkin_stage_work_bounds)

find_program(ARKIN_VALGRIND valgrind)
find_path(ARKIN_CALLGRIND_INCLUDE valgrind/callgrind.h)
if(NOT ARKIN_SANITIZE STREQUAL "" OR NOT ARKIN_VALGRIND OR NOT ARKIN_CALLGRIND_INCLUDE)
  return()
endif()

add_executable(stage_work ${ARKIN_STAGE_WORK_DIR}/stage_work.cpp ${ARKIN_STAGE_WORK_DIR}/stage_cases.cpp)
target_include_directories(stage_work PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(stage_work SYSTEM PRIVATE ${ARKIN_CALLGRIND_INCLUDE})
target_link_libraries(stage_work PRIVATE arkin::heap_guard arkin::firmware arkin::vision arkin::kinematics
                                         arkin::render arkin_project_options)
add_executable(stage_work_check ${ARKIN_STAGE_WORK_DIR}/stage_work_check.cpp)
target_link_libraries(stage_work_check PRIVATE arkin_stage_work_bounds arkin_project_options)

# Without valgrind: every case does what its name claims (caps hit, singularities flagged ...) without heap.
add_test(NAME stage_work_outcomes COMMAND stage_work --source-dir ${PROJECT_SOURCE_DIR})
set_tests_properties(stage_work_outcomes PROPERTIES LABELS "unit;callgrind" TIMEOUT 120)

set(stage_work_run ${CMAKE_COMMAND} -DVALGRIND=${ARKIN_VALGRIND} -DSTAGE_WORK=$<TARGET_FILE:stage_work>
    -DCHECK=$<TARGET_FILE:stage_work_check> -DBOUNDS=${ARKIN_STAGE_WORK_DIR}/bounds.toml
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR})
# Every case under callgrind against its bound and its stage's ratio to the typical case. The bounds are
# instruction counts of the release preset's code (GCC, -O2): another compiler or optimisation level compiles
# other instructions, so other builds run the cases (above) but not the bounds.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_BUILD_TYPE STREQUAL "RelWithDebInfo"
   AND CMAKE_CXX_FLAGS_RELWITHDEBINFO MATCHES "-O2")
  add_test(NAME stage_work_callgrind
           COMMAND ${stage_work_run} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/stage_work_callgrind
                   -P ${ARKIN_STAGE_WORK_DIR}/run_under_callgrind.cmake)
  set_tests_properties(stage_work_callgrind PROPERTIES LABELS "unit;callgrind" TIMEOUT 600)
endif()
# The check itself: a measured call that is not collected (broken bracket) must fail as "0 instructions".
add_test(NAME stage_work_callgrind_rejects_uncollected_case
         COMMAND ${stage_work_run} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/stage_work_uncollected
                 "-DARGS=--no-collect;--case;fk.typical" "-DEXPECT_FAILURE=case fk.typical: measured 0 instructions"
                 -P ${ARKIN_STAGE_WORK_DIR}/run_under_callgrind.cmake)
set_tests_properties(stage_work_callgrind_rejects_uncollected_case PROPERTIES LABELS "unit;callgrind" TIMEOUT 300)
