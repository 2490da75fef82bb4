# arkin::hal — the realtime side of the hardware abstraction (libc + base only; builds for aarch64):
# CAN transports (SocketCAN, in-process loopback), the CANopen / CiA 402 master, the command gate,
# realtime thread setup. arkin::virtual_arm + arkin-arm: the simulated CiA 402 arm.
arkin_module(hal
  SOURCES
    can/bus_status.cpp
    can/loopback_bus.cpp
    can/socketcan_transport.cpp
    can/candump_line.cpp
    can/lockstep_barrier.cpp
    canopen/sdo_protocol.cpp
    canopen/eds.cpp
    cia402/drive_state.cpp
    safety/command_gate.cpp
    master/bus_config.cpp
    master/can_cycle.cpp
    master/bring_up.cpp
    realtime/realtime_thread.cpp
    stream/target_csv.cpp
    stream/stream_session.cpp
  DEPS arkin::base)
find_package(Threads REQUIRED)
target_link_libraries(arkin_hal PUBLIC Threads::Threads)

arkin_module(virtual_arm
  SOURCES
    virtual_arm/arm_model.cpp
    virtual_arm/drive_node.cpp
    virtual_arm/virtual_arm.cpp
    virtual_arm/node_list.cpp
    virtual_arm/arm_profile.cpp
    virtual_arm/bus_arm.cpp
    virtual_arm/drive_eds.cpp
  DEPS arkin::hal arkin::config)

# The drives of a real arm from a TOML file or a scene's [can] table (start-up only: toml++).
arkin_module(drive_setup
  SOURCES
    master/drive_file.cpp
  DEPS arkin::hal arkin::config)

add_executable(arkin-arm virtual_arm/main.cpp)
target_link_libraries(arkin-arm PRIVATE arkin::virtual_arm arkin_project_options)
set_target_properties(arkin-arm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# `arkin can-stream --can loopback` runs the virtual arm in-process: the arkin program (declared later, in
# firmware_like/) links arkin_hal by itself; add the arm once that target exists.
function(arkin_hal_link_virtual_arm)
  if(TARGET arkin)
    target_link_libraries(arkin PRIVATE arkin_virtual_arm)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL arkin_hal_link_virtual_arm)

# Host-side parts (OpenCV cameras and sinks, arkin::hal_opencv) add themselves as sub-folders with their
# own CMakeLists.txt, each guarded by ARKIN_WITH_OPENCV; nothing above depends on them.
foreach(part camera sink opencv http)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
