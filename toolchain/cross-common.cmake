# Shared by the cross toolchain files: search libraries in the target's sysroot only, and use the host's
# architecture-independent headers (Eigen, GoogleTest sources) from their own folders.
set(CMAKE_FIND_ROOT_PATH /usr/${ARKIN_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# Eigen's CMake package and headers are architecture-independent.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "")
