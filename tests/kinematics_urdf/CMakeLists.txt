# The host-side model loading (arkin::kinematics_urdf): URDF import details, package paths, what is refused,
# the one loader by content, the TOML writer's round trip, the TOML visual keys. Uses models/urdf/.
if(TARGET arkin_kinematics_urdf)
  arkin_test(kinematics_model_file_test SOURCES model_file_test.cpp DEPS arkin::kinematics_urdf LABELS host)
  target_compile_definitions(kinematics_model_file_test PRIVATE ARKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
