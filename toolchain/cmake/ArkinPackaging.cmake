# Install layout (FHS) and Debian packages (CPack): arkin (the program, its service and /etc/arkin/scene.toml),
# arkin-arm (the virtual CiA 402 arm) and arkin-data (models, scenes, patterns, boards in share/arkin).
# `cmake --install build/release --prefix /usr`, or `make package` (cpack: build/release/packages/*.deb); the
# firmware build cross-compiled for a board: `make package-arm` (build/aarch64/packages, build/armhf/packages).
include(GNUInstallDirs)

install(TARGETS arkin RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT arkin)
install(TARGETS arkin-arm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT arkin-arm)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models ${PROJECT_SOURCE_DIR}/scenes
        DESTINATION ${CMAKE_INSTALL_DATADIR}/arkin COMPONENT arkin-data
        PATTERN "*.py" EXCLUDE)
install(FILES ${PROJECT_SOURCE_DIR}/hal/virtual_arm/arkin-arm.eds ${PROJECT_SOURCE_DIR}/docs/examples/ur5_drives.toml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/arkin/examples COMPONENT arkin-data)

# The service's scene: the demo scene with its paths made absolute into the packages' /usr/share/arkin, outputs in
# /var/lib/arkin (the service's StateDirectory).
file(READ ${PROJECT_SOURCE_DIR}/scenes/demo.toml demo_scene)
set(arkin_share "/usr/${CMAKE_INSTALL_DATADIR}/arkin")
string(REPLACE "\"../models/" "\"${arkin_share}/models/" service_scene "${demo_scene}")
string(REGEX REPLACE "sinks = \\[[^]]*\\]" "sinks = [\"none\"]" service_scene "${service_scene}")
string(REPLACE "\"../out/" "\"/var/lib/arkin/" service_scene "${service_scene}")
string(PREPEND service_scene "# The scene the arkin service runs (systemctl status arkin). Edit the camera, the markers, the robot and\n# [can] for the cell; every key: /usr/share/doc/arkin or docs/SCENE.md.\n")
file(WRITE ${CMAKE_BINARY_DIR}/packaging/scene.toml "${service_scene}")
install(FILES ${CMAKE_BINARY_DIR}/packaging/scene.toml DESTINATION /etc/arkin COMPONENT arkin)
install(FILES ${PROJECT_SOURCE_DIR}/toolchain/packaging/arkin.service DESTINATION lib/systemd/system COMPONENT arkin)
file(WRITE ${CMAKE_BINARY_DIR}/packaging/conffiles "/etc/arkin/scene.toml\n")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME arkin)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "arkin developers <arkin@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "augmented-reality multibody animation loop for a robot arm")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL arkin arkin-arm arkin-data)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
if(CMAKE_CROSSCOMPILING)
  # Board packages from a cross build (the firmware build for arm64 / armhf): the architecture named for dpkg, and
  # the dependencies written out, since dpkg-shlibdeps cannot read the cross toolchain's libraries (they are not
  # installed as multiarch packages). The firmware build needs libc and the C++ runtime only (docs/DEPLOY.md).
  if(CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
  elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
    set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE armhf)
  else()
    message(FATAL_ERROR "packages for ${CMAKE_SYSTEM_PROCESSOR}: no Debian architecture known")
  endif()
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS OFF)
  set(arkin_runtime_depends "libc6 (>= 2.34), libstdc++6 (>= 12), libgcc-s1")
  set(CPACK_DEBIAN_ARKIN-ARM_PACKAGE_DEPENDS "${arkin_runtime_depends}")
  set(CPACK_DEBIAN_ARKIN_PACKAGE_DEPENDS "arkin-data (= ${PROJECT_VERSION}), ${arkin_runtime_depends}")
else()
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  set(CPACK_DEBIAN_ARKIN_PACKAGE_DEPENDS "arkin-data (= ${PROJECT_VERSION})")
endif()
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_ARKIN_PACKAGE_NAME arkin)
set(CPACK_DEBIAN_ARKIN_PACKAGE_CONTROL_EXTRA ${CMAKE_BINARY_DIR}/packaging/conffiles)
set(CPACK_DEBIAN_ARKIN-ARM_PACKAGE_NAME arkin-arm)
set(CPACK_DEBIAN_ARKIN-DATA_PACKAGE_NAME arkin-data)
set(CPACK_DEBIAN_ARKIN-DATA_PACKAGE_ARCHITECTURE all)
set(CPACK_COMPONENT_ARKIN_DESCRIPTION "the arkin program and its service")
set(CPACK_COMPONENT_ARKIN-ARM_DESCRIPTION "a virtual CiA 402 robot arm on SocketCAN, for tests without drives")
set(CPACK_COMPONENT_ARKIN-DATA_DESCRIPTION "arkin's robot models, scenes, marker patterns and boards")
include(CPack)
