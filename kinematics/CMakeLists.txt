# Kinematics and multibody dynamics: Eigen + base (+ the TOML reader in start-up loaders) only, so it
# builds for the board too. The URDF importer needs urdfdom and is host-only (arkin::kinematics_urdf).
arkin_module(kinematics
  SOURCES robot_model.cpp model_toml.cpp forward_kinematics.cpp jacobian.cpp ik_closed_form.cpp ik_numerical.cpp
          dynamics.cpp simulation.cpp trajectory_csv.cpp shape_distance.cpp link_proxies.cpp interference.cpp
          reach_envelope.cpp model_toml_writer.cpp trajectory_mapping.cpp model_format.cpp
  DEPS arkin::base arkin::config)

if(ARKIN_WITH_OPENCV)
  find_package(urdfdom QUIET)
  find_path(ARKIN_URDF_INCLUDE urdf_parser/urdf_parser.h PATH_SUFFIXES urdfdom)
  find_library(ARKIN_URDFDOM_MODEL urdfdom_model)
  if(ARKIN_URDF_INCLUDE AND ARKIN_URDFDOM_MODEL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/urdf_import.cpp)
    find_library(ARKIN_CONSOLE_BRIDGE console_bridge REQUIRED)
    # model_file.cpp: the one loader every command and the loop use (TOML or URDF, by content).
    arkin_module(kinematics_urdf SOURCES urdf_import.cpp model_file.cpp DEPS arkin::kinematics)
    target_include_directories(arkin_kinematics_urdf SYSTEM PUBLIC ${ARKIN_URDF_INCLUDE})
    target_link_libraries(arkin_kinematics_urdf PUBLIC ${ARKIN_URDFDOM_MODEL} ${ARKIN_CONSOLE_BRIDGE})
  endif()
endif()

# The per-call files (FK, Jacobian, IK, dynamics) with -O3 in optimised builds, as vision's and render's per-frame
# files: at these sizes GCC's -O2 leaves Eigen's fixed 3 x 3 products partly rolled.
set_source_files_properties(jacobian.cpp ik_closed_form.cpp ik_numerical.cpp
                            PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release,RelWithDebInfo>:-O3>")
# FK without GCC's vectorizers: its products are written out element by element so that every frame is stored and
# read in the same widths, and the vectorizers would pack them into pairs that straddle the stores again
# (forward_kinematics.cpp; UR5 FK 156 -> 130 ns).
set_source_files_properties(
  forward_kinematics.cpp PROPERTIES COMPILE_OPTIONS
                                    "$<$<CONFIG:Release,RelWithDebInfo>:-O3;$<$<CXX_COMPILER_ID:GNU>:-fno-tree-vectorize>>")
# The dynamics without GCC's straight-line vectorizer: it packs the written-out spatial algebra into pairs
# through stack shuffles, and the recursions then wait on failed store forwarding (RNEA 0.60 -> 0.50 us).
set_source_files_properties(
  dynamics.cpp PROPERTIES COMPILE_OPTIONS
                          "$<$<CONFIG:Release,RelWithDebInfo>:-O3;$<$<CXX_COMPILER_ID:GNU>:-fno-tree-slp-vectorize>>")
