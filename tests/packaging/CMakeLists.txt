# The Debian packages of the host program (toolchain/cmake/ArkinPackaging.cmake): contents, dependencies, and the
# unpacked program run from another folder.
if(ARKIN_HOST_PROGRAM AND TARGET arkin-arm)
  add_test(NAME packaging_debs
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/debs)
  set_tests_properties(packaging_debs PROPERTIES LABELS "cli;packaging" TIMEOUT 300 RUN_SERIAL TRUE)
endif()
