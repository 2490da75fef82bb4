# Shared by the cross toolchain files: search libraries in the target's sysroot only, and use the host's
# architecture-independent headers (Eigen, GoogleTest sources) from their own folders.
set(CMAKE_FIND_ROOT_PATH /usr/${ARKIN_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# Eigen's CMake package and headers are architecture-independent.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "")
# No fused multiply-add contraction (GCC contracts a * b + c into fmadd on aarch64 by default): the board builds
# round like the x86-64 ones, so a lockstep run gives the same frames, joint targets and summary bit for bit
# (tests/cross/compare_runs.sh; docs/DEPLOY.md). Measured on the demo: with contraction the first frame differs.
set(CMAKE_C_FLAGS_INIT "-ffp-contract=off")
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=off")
