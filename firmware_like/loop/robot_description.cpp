// The host build's robot loaders: URDF (urdfdom) and assimp meshes besides TOML and VRML.
#include "firmware_like/loop/robot_description.hpp"

#include "kinematics/model_file.hpp"
#include "render/mesh_import.hpp"

namespace arkin::robot_description {

kinematics::BuiltModel load_model(const std::string& path, const std::vector<std::string>& package_paths) {
  if (is_vrml_path(path)) return load_vrml_model(path);
  kinematics::UrdfOptions urdf;
  urdf.package_paths = package_paths;
  return kinematics::load_model_file(path, urdf);
}

render::LoadReport load_other_mesh(const std::string& path, render::MeshSetBuilder& builder, std::uint16_t body) {
  return render::load_mesh_file_assimp(path, builder, body);
}

robot_meshes::LoadOptions mesh_options() {
  robot_meshes::LoadOptions options;
  options.other_formats = &load_other_mesh;
  return options;
}

loop::RobotLoaders host_loaders() {
  loop::RobotLoaders loaders;
  loaders.model = &load_model;
  loaders.other_mesh_formats = &load_other_mesh;
  return loaders;
}

}  // namespace arkin::robot_description
