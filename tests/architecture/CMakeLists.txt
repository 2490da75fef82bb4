# The include rules of docs/ARCHITECTURE.md (folders and the rooms of firmware_like/), checked on the source tree.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME architecture_include_rules
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/include_rules.py ${PROJECT_SOURCE_DIR})
set_tests_properties(architecture_include_rules PROPERTIES LABELS "unit")
