# Side-by-side benchmarks against the reference libraries, one folder per module.
find_package(benchmark REQUIRED)
foreach(module vision kinematics render hal firmware_like)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
