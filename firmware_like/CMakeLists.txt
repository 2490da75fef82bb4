# arkin::firmware: the realtime loop — scene loading and start-up, the frame pipeline, the CAN link, the
# synthetic camera. Core: Eigen + libc + the other core modules; builds for boards too.
# arkin::pen: the tracked pen (pivot calibration, stillness, frame picking, its synthetic world) — vision only.
arkin_module(pen SOURCES pen/pivot_calibration.cpp pen/frame_picking.cpp pen/pen_script.cpp pen/pen_camera.cpp
             DEPS arkin::vision)
arkin_module(firmware
  SOURCES scene/scene.cpp scene/scene_edit.cpp synthetic/demo_script.cpp synthetic/synthetic_camera.cpp
          loop/telemetry.cpp loop/marker_tracking.cpp loop/robot_meshes.cpp loop/can_link.cpp loop/frame_pipeline.cpp
          loop/frame_overlays.cpp loop/frame_dynamics.cpp loop/dynamic_follower.cpp loop/loop_setup.cpp
  DEPS arkin::config arkin::vision arkin::kinematics arkin::render arkin::hal arkin::virtual_arm arkin::drive_setup
       arkin::hal_camera_frame arkin::pen)

# The loop's VRML robot models are core (render's VRML reader); URDF and assimp meshes are host only.
target_sources(arkin_firmware PRIVATE loop/robot_vrml_model.cpp)

# The arkin program, in two builds (docs/DEPLOY.md, "The firmware build"):
#   host      ARKIN_WITH_OPENCV=ON: CLI11, OpenCV image and video I/O, urdfdom, assimp: every subcommand.
#   firmware  without OpenCV (the aarch64/armhf presets): the realtime core, V4L2 capture, PNG/fb/hash sinks,
#             TOML/VRML models; the subcommands that need OpenCV or urdfdom are left out (`arkin X` says so).
# A host build with the SocketCAN sandbox tests also builds the firmware one (target arkin-firmware,
# bin/firmware/arkin): those tests run it, because the host program's 265 shared libraries take 2-6 s to load in the user-mode-linux guest, where
# the firmware build's 6 take 0.3 s; on a board it is the build that drives the CAN bus.
set(ARKIN_OPENCV_COMMANDS calibrate detect marker model patt pen registration render workspace)
# CLI11 is header-only: cross builds use the host's copy, in a folder of its own (not all of /usr/include).
find_path(ARKIN_CLI11_INCLUDE CLI/CLI.hpp PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
set(cli11_dir ${CMAKE_BINARY_DIR}/cli11-headers)
file(MAKE_DIRECTORY ${cli11_dir})
if(NOT EXISTS ${cli11_dir}/CLI)
  file(CREATE_LINK ${ARKIN_CLI11_INCLUDE}/CLI ${cli11_dir}/CLI SYMBOLIC)
endif()
add_library(arkin_cli11 INTERFACE)
target_include_directories(arkin_cli11 SYSTEM INTERFACE ${cli11_dir})
arkin_module(firmware_loop
             SOURCES loop/latency_plot_firmware.cpp loop/loop_runner.cpp loop/robot_description_firmware.cpp
             DEPS arkin::firmware arkin::hal_v4l2 arkin::hal_sinks_firmware arkin::hal_http_none)
target_compile_definitions(arkin_firmware_loop PRIVATE ARKIN_FIRMWARE_BUILD=1)
if(ARKIN_WITH_OPENCV)
  # Subcommands read and write images and video at the edges (PNG out, image files in).
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d highgui aruco)
  # loop/robot_description.cpp: URDF models (urdfdom) and COLLADA/OBJ meshes (assimp), host only like OpenCV.
  arkin_module(firmware_host SOURCES loop/latency_plot.cpp loop/loop_runner.cpp loop/robot_description.cpp
               DEPS arkin::firmware arkin::hal_opencv arkin::hal_http arkin::kinematics_urdf arkin::render_assimp ${OpenCV_LIBS})
  target_compile_definitions(arkin_firmware_host PRIVATE ARKIN_FIRMWARE_BUILD=0)
endif()

execute_process(COMMAND git describe --tags --always --dirty
                WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE ARKIN_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ARKIN_GIT_DESCRIBE)
  set(ARKIN_GIT_DESCRIBE "${PROJECT_VERSION}-unknown")
endif()

# Subcommands are compiled into the executable itself so their static registrations are kept.
file(GLOB ARKIN_ALL_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
# A unity build in two batches: CLI11 is header-only and its inline functions cost 10-30 s of compile time
# per file that includes it (most of that under the sanitizers); compiled per batch, not per subcommand.
# Each subcommand therefore keeps its file-local names in a namespace named after it, not an anonymous one.
# `make lint` turns it off so that the compile commands name each subcommand's file.
option(ARKIN_UNITY_COMMANDS "Compile the subcommands in unity batches" ON)

# arkin_program(TARGET VARIANT BIN_DIR LIBS...): the program in one build variant (host or firmware).
function(arkin_program target variant bin_dir)
  set(ARKIN_BUILD_VARIANT ${variant})
  set(sources ${ARKIN_ALL_COMMAND_SOURCES})
  if(variant STREQUAL "host")
    set(ARKIN_FIRMWARE_BUILD false)
    set(ARKIN_ABSENT_COMMANDS "")
  else()
    set(ARKIN_FIRMWARE_BUILD true)
    list(JOIN ARKIN_OPENCV_COMMANDS " " ARKIN_ABSENT_COMMANDS)
    foreach(command ${ARKIN_OPENCV_COMMANDS})
      list(REMOVE_ITEM sources ${CMAKE_CURRENT_SOURCE_DIR}/commands/${command}.cpp)
    endforeach()
  endif()
  set(generated ${CMAKE_CURRENT_BINARY_DIR}/generated_${variant})
  configure_file(version.hpp.in ${generated}/firmware_like/version.hpp @ONLY)
  add_executable(${target} main.cpp command_registry.cpp data_paths.cpp ${sources})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR} ${generated})
  # Shipped data (firmware_like/data_paths.hpp): PREFIX/share/arkin when installed, the source tree when the program
  # runs inside this build tree.
  target_compile_definitions(${target} PRIVATE ARKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ARKIN_BUILD_BIN_DIR="${bin_dir}")
  # The heap guard lets the realtime loop prove, at run time, that nothing allocates after freeze.
  target_link_libraries(${target} PRIVATE arkin::firmware ${ARGN} arkin::heap_guard arkin_project_options arkin::config
                                           arkin::vision arkin::kinematics arkin::render arkin::hal)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME arkin RUNTIME_OUTPUT_DIRECTORY ${bin_dir}
                                             UNITY_BUILD ${ARKIN_UNITY_COMMANDS} UNITY_BUILD_BATCH_SIZE 9)
endfunction()

if(ARKIN_WITH_OPENCV)
  find_package(CLI11 REQUIRED)
  arkin_program(arkin host ${CMAKE_BINARY_DIR}/bin arkin::firmware_host CLI11::CLI11 ${OpenCV_LIBS} arkin_hal_opencv)
  if(ARKIN_VCAN_TESTS)
    arkin_program(arkin-firmware firmware ${CMAKE_BINARY_DIR}/bin/firmware arkin::firmware_loop arkin_cli11)
  endif()
else()
  arkin_program(arkin firmware ${CMAKE_BINARY_DIR}/bin arkin::firmware_loop arkin_cli11)
endif()
