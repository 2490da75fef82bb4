arkin_module(base SOURCES status.cpp output_path.cpp trajectory_table.cpp DEPS Eigen3::Eigen)

# The heap guard is an object library: its malloc/operator new definitions must land in the executable
# itself (a static archive member nobody references would be dropped by the linker).
add_library(arkin_heap_guard OBJECT heap_guard.cpp)
add_library(arkin::heap_guard ALIAS arkin_heap_guard)
target_include_directories(arkin_heap_guard PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(arkin_heap_guard PRIVATE arkin_project_options)
target_link_options(arkin_heap_guard INTERFACE $<TARGET_PROPERTY:arkin_project_options,INTERFACE_LINK_OPTIONS>)

# Start-up configuration (TOML). toml++'s implementation is compiled once, in reader.cpp, so host and
# cross builds use the same headers and no shared library.
find_path(ARKIN_TOMLPP_INCLUDE toml++/toml.h PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
arkin_module(config SOURCES config/reader.cpp DEPS arkin::base)
arkin_toml_include(arkin_config)
