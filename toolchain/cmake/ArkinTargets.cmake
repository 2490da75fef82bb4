# Shared target helpers: warnings, sanitizers, the project's conventions.

set(ARKIN_SANITIZE "" CACHE STRING "Sanitizers for project code: empty, address, thread")

add_library(arkin_project_options INTERFACE)
target_compile_options(arkin_project_options INTERFACE -Wall -Wextra -Wpedantic -Werror)
# GCC 12 reports impossible memcpy overlaps inside libstdc++'s std::string operator+ at -O2/-O3
# (GCC bug 105329); it is a false positive in the standard library, not in our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(arkin_project_options INTERFACE -Wno-restrict)
endif()
if(ARKIN_SANITIZE STREQUAL "address")
  target_compile_options(arkin_project_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                         -fno-sanitize-recover=undefined)
  target_link_options(arkin_project_options INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(arkin_project_options INTERFACE ARKIN_SANITIZER=1)
elseif(ARKIN_SANITIZE STREQUAL "thread")
  target_compile_options(arkin_project_options INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(arkin_project_options INTERFACE -fsanitize=thread)
  target_compile_definitions(arkin_project_options INTERFACE ARKIN_SANITIZER=1)
elseif(NOT ARKIN_SANITIZE STREQUAL "")
  message(FATAL_ERROR "ARKIN_SANITIZE must be empty, address or thread, got '${ARKIN_SANITIZE}'")
endif()

# arkin_module(NAME SOURCES... [DEPS ...]) -> static library arkin_NAME, alias arkin::NAME.
function(arkin_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(arkin_${name} STATIC ${ARG_SOURCES})
  add_library(arkin::${name} ALIAS arkin_${name})
  target_include_directories(arkin_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(arkin_${name} PUBLIC ${ARG_DEPS} PRIVATE arkin_project_options ${ARG_PRIVATE_DEPS})
  # Sanitizer flags must reach every consumer's link step too.
  target_link_options(arkin_${name} INTERFACE $<TARGET_PROPERTY:arkin_project_options,INTERFACE_LINK_OPTIONS>)
endfunction()

# arkin_test(NAME SOURCES... DEPS ... [LABELS ...]): a GoogleTest binary with the heap guard linked in.
function(arkin_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE arkin::heap_guard ${ARG_DEPS} GTest::gtest GTest::gtest_main
                                        arkin_project_options)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  set(labels unit ${ARG_LABELS})
  add_test(NAME ${name} COMMAND ${name} --gtest_brief=1)
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TIMEOUT 600)
endfunction()

# toml++ is used header-declared with its implementation compiled in base/config/reader.cpp. Cross
# compilers must not see the host's /usr/include as a whole, so they get a folder holding only toml++.
function(arkin_toml_include target)
  if(CMAKE_CROSSCOMPILING)
    set(dir ${CMAKE_BINARY_DIR}/host-headers)
    file(MAKE_DIRECTORY ${dir})
    if(NOT EXISTS ${dir}/toml++)
      file(CREATE_LINK ${ARKIN_TOMLPP_INCLUDE}/toml++ ${dir}/toml++ SYMBOLIC)
    endif()
    target_include_directories(${target} SYSTEM PUBLIC ${dir})
  endif()
endfunction()
