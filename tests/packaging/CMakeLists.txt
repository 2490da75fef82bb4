# The Debian packages of the host program (toolchain/cmake/ArkinPackaging.cmake): contents, dependencies, and the
# unpacked program run from another folder.
if(ARKIN_HOST_PROGRAM AND TARGET arkin-arm)
  add_test(NAME packaging_debs
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/debs)
  set_tests_properties(packaging_debs PROPERTIES LABELS "cli;packaging" TIMEOUT 300 RUN_SERIAL TRUE)
endif()
# The board packages of a cross build (the firmware build for arm64 / armhf): architecture, contents, ELF machine,
# and the unpacked program run under qemu-user. `ctest --preset aarch64 -L packaging` (not in `make test`).
if(CMAKE_CROSSCOMPILING AND TARGET arkin AND TARGET arkin-arm)
  if(CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
    set(arkin_deb_arch arm64)
    set(arkin_elf_machine AArch64)
  else()
    set(arkin_deb_arch armhf)
    set(arkin_elf_machine ARM)
  endif()
  add_test(NAME packaging_debs_${arkin_deb_arch}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cross_package_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/debs
                   ${arkin_deb_arch} ${arkin_elf_machine} ${CMAKE_CROSSCOMPILING_EMULATOR})
  set_tests_properties(packaging_debs_${arkin_deb_arch} PROPERTIES LABELS "cli;packaging" TIMEOUT 600 RUN_SERIAL TRUE)
endif()
