# Shared by the cross toolchain files: search libraries in the target's sysroot only, and use the host's
# architecture-independent headers (Eigen, GoogleTest sources) from their own folders.
set(CMAKE_FIND_ROOT_PATH /usr/${ARKIN_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# Eigen's CMake package and headers are architecture-independent.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "")
# Bit-for-bit the x86-64 arithmetic, so that a lockstep run gives the same frames, joint targets and summary on the
# board as on the build machine (tests/cross/compare_runs.sh; docs/DEPLOY.md, measured on 240 demo frames):
#   -ffp-contract=off      GCC contracts a * b + c into fmadd on aarch64 by default: frame 1 already differed;
#   EIGEN_DONT_VECTORIZE   Eigen's NEON packets fuse multiply-adds through intrinsics (vfmaq), which the flag does
#                          not reach: the frames differed from frame 2 on.
# Eigen is then scalar on the board (its speed there is not measured yet); `-DCMAKE_CXX_FLAGS=` turns both off.
set(CMAKE_C_FLAGS_INIT "-ffp-contract=off")
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=off -DEIGEN_DONT_VECTORIZE")
