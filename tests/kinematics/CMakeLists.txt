# Kinematics tests. The core binaries need only Eigen + base (they also run on aarch64 under qemu);
# the KDL oracle test and the arkin subcommand tests are host-only.
arkin_test(kinematics_model_test SOURCES model_loader_test.cpp DEPS arkin::kinematics LABELS core)
arkin_test(kinematics_fk_ik_test SOURCES forward_kinematics_test.cpp ik_closed_form_test.cpp ik_numerical_test.cpp
           ik_structure_test.cpp DEPS arkin::kinematics LABELS core)
arkin_test(kinematics_dynamics_test SOURCES dynamics_test.cpp simulation_test.cpp DEPS arkin::kinematics LABELS core)
arkin_test(kinematics_interference_test SOURCES shape_distance_test.cpp interference_test.cpp DEPS arkin::kinematics
           LABELS core)

if(ARKIN_WITH_OPENCV)
  find_package(orocos_kdl QUIET)
  if(orocos_kdl_FOUND)
    arkin_test(kinematics_kdl_oracle_test SOURCES kdl_oracle_test.cpp DEPS arkin::kinematics ${orocos_kdl_LIBRARIES}
               LABELS host)
    target_include_directories(kinematics_kdl_oracle_test SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  endif()
  if(TARGET arkin_kinematics_urdf)
    arkin_test(kinematics_urdf_test SOURCES urdf_import_test.cpp DEPS arkin::kinematics_urdf LABELS host)
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.cmake)
  endif()
endif()
