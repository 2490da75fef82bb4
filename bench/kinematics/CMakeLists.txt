# Kinematics and dynamics side by side with KDL and MuJoCo (one program, one core; see
# docs/BENCHMARKS.md for the protocol and the numbers).
# The interference check alone (no reference library; docs/BENCHMARKS.md).
add_executable(interference_bench interference_bench.cpp)
target_link_libraries(interference_bench PRIVATE arkin::kinematics benchmark::benchmark arkin_project_options)
target_include_directories(interference_bench PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(interference_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Solve rates and step counts of the numerical IK (no reference library; docs/BENCHMARKS.md).
add_executable(ik_rates ik_rates.cpp)
target_link_libraries(ik_rates PRIVATE arkin::kinematics arkin_project_options)
target_include_directories(ik_rates PRIVATE ${PROJECT_SOURCE_DIR})

find_package(orocos_kdl QUIET)
find_library(ARKIN_MUJOCO_LIBRARY mujoco)
find_path(ARKIN_MUJOCO_INCLUDE mujoco/mujoco.h)
if(NOT orocos_kdl_FOUND OR NOT ARKIN_MUJOCO_LIBRARY OR NOT ARKIN_MUJOCO_INCLUDE)
  message(STATUS "bench/kinematics: KDL or MuJoCo missing, benchmark not built")
  return()
endif()
add_executable(kinematics_bench kinematics_bench.cpp)
target_link_libraries(kinematics_bench PRIVATE arkin::kinematics ${orocos_kdl_LIBRARIES} ${ARKIN_MUJOCO_LIBRARY}
                                               arkin_project_options)
target_include_directories(kinematics_bench SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${ARKIN_MUJOCO_INCLUDE})
target_include_directories(kinematics_bench PRIVATE ${PROJECT_SOURCE_DIR})
