# arkin::hal_http — the live operator view (docs/LIVE_VIEW.md): cpp-httplib (Debian's libcpp-httplib-dev: the
# split build, a shared library and its header) and libjpeg-turbo's TurboJPEG API (libturbojpeg0-dev), both found
# through pkg-config. Without them, and in the firmware build, the loop says "not in this build" for --http
# (live_view_none.cpp).
find_package(PkgConfig QUIET)
# Host build only: the firmware build keeps to libc, libm, libstdc++ and libgcc_s (docs/DEPLOY.md).
if(PKG_CONFIG_FOUND AND ARKIN_WITH_OPENCV AND NOT CMAKE_CROSSCOMPILING)
  pkg_check_modules(ARKIN_HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
  pkg_check_modules(ARKIN_TURBOJPEG QUIET IMPORTED_TARGET libturbojpeg)
endif()
if(ARKIN_HTTPLIB_FOUND AND ARKIN_TURBOJPEG_FOUND)
  set(ARKIN_WITH_HTTP ON CACHE INTERNAL "")
  arkin_module(hal_http SOURCES live_ring.cpp live_view.cpp live_page.cpp DEPS arkin::base)
  target_link_libraries(arkin_hal_http PRIVATE PkgConfig::ARKIN_HTTPLIB PkgConfig::ARKIN_TURBOJPEG Threads::Threads)
else()
  set(ARKIN_WITH_HTTP OFF CACHE INTERNAL "")
  message(STATUS "arkin: live view off (host build only, with cpp-httplib and libjpeg-turbo found through pkg-config)")
  arkin_module(hal_http SOURCES live_ring.cpp live_view_none.cpp DEPS arkin::base)
endif()
# The firmware build's program (also built by a host build for the SocketCAN tests) never has the view.
arkin_module(hal_http_none SOURCES live_ring.cpp live_view_none.cpp DEPS arkin::base)
