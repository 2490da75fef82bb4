# Tests sit in tests/<module>/, one folder per module, included as the module arrives.
foreach(module architecture base vision kinematics kinematics_urdf render hal hal_io firmware_like integration sandbox
               packaging)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
