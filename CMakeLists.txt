cmake_minimum_required(VERSION 3.25)
project(arkin VERSION 0.1.0 LANGUAGES C CXX)

# The realtime core (base, vision, kinematics, render, hal/can) needs Eigen and libc only.
# ON adds the host side: OpenCV camera/sinks, reference libraries for tests and benchmarks.
option(ARKIN_WITH_OPENCV "Build the host side (OpenCV, reference libraries, the full arkin program)" ON)
option(ARKIN_BUILD_TESTS "Build the tests" ON)
option(ARKIN_BUILD_BENCH "Build the benchmarks" ON)
option(ARKIN_VCAN_TESTS "Register the user-mode-linux vcan sandbox tests" ON)
option(ARKIN_FUZZ "Build libFuzzer targets (clang only)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

# ccache makes rebuilds (and CI on a machine that built before) cheap; the Makefile sets its base dir so
# clones in other folders share hits.
find_program(ARKIN_CCACHE ccache)
if(ARKIN_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${ARKIN_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${ARKIN_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/toolchain/cmake)
include(ArkinTargets)

# Eigen is header-only and architecture-independent: cross builds use the host's copy.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(ARKIN_BUILD_TESTS)
  enable_testing()
  if(CMAKE_CROSSCOMPILING)
    # No target-architecture GoogleTest package: build Debian's shipped sources for the target.
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL SYSTEM)
  else()
    find_package(GTest REQUIRED)
  endif()
endif()

# Modules appear as their code arrives; each folder's CMakeLists.txt declares arkin::<module>.
foreach(module base vision kinematics render hal firmware_like)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# The host program (every subcommand) or the firmware build of it (docs/DEPLOY.md): tests of subcommands that need
# OpenCV run with the host program only.
if(TARGET arkin AND ARKIN_WITH_OPENCV)
  set(ARKIN_HOST_PROGRAM ON)
else()
  set(ARKIN_HOST_PROGRAM OFF)
endif()
if(ARKIN_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(ARKIN_BUILD_BENCH AND ARKIN_WITH_OPENCV AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# Install rules and Debian packages of the host program (toolchain/cmake/ArkinPackaging.cmake).
if(TARGET arkin AND TARGET arkin-arm)
  include(ArkinPackaging)
endif()
