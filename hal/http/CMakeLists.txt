# arkin::hal_http — the live operator view (docs/LIVE_VIEW.md): cpp-httplib (Debian's libcpp-httplib-dev: the
# split build, a shared library and its header) and libjpeg-turbo's TurboJPEG API (libturbojpeg0-dev), both found
# through pkg-config. Without them (cross builds: no arm64/armhf copies installed) the loop says "not in this
# build" for --http (live_view_none.cpp).
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND AND NOT CMAKE_CROSSCOMPILING)  # no target-architecture copies installed
  pkg_check_modules(ARKIN_HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
  pkg_check_modules(ARKIN_TURBOJPEG QUIET IMPORTED_TARGET libturbojpeg)
endif()
if(ARKIN_HTTPLIB_FOUND AND ARKIN_TURBOJPEG_FOUND)
  set(ARKIN_WITH_HTTP ON CACHE INTERNAL "")
  arkin_module(hal_http SOURCES live_ring.cpp live_view.cpp live_page.cpp DEPS arkin::base)
  target_link_libraries(arkin_hal_http PRIVATE PkgConfig::ARKIN_HTTPLIB PkgConfig::ARKIN_TURBOJPEG Threads::Threads)
else()
  set(ARKIN_WITH_HTTP OFF CACHE INTERNAL "")
  message(STATUS "arkin: live view off (cpp-httplib or libjpeg-turbo not found through pkg-config)")
  arkin_module(hal_http SOURCES live_ring.cpp live_view_none.cpp DEPS arkin::base)
endif()
