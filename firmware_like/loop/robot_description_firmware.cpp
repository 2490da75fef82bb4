// The firmware build's robot loaders (no urdfdom, no assimp): native TOML and OpenHRP VRML models, VRML97 and
// STL meshes. A URDF is named as such, with the way to a TOML model.
#include "firmware_like/loop/robot_description.hpp"
#include "kinematics/model_format.hpp"
#include "kinematics/model_toml.hpp"

namespace arkin::robot_description {

kinematics::BuiltModel load_model(const std::string& path, const std::vector<std::string>& /*package_paths*/) {
  if (is_vrml_path(path)) return load_vrml_model(path);
  if (kinematics::model_file_format(path) == kinematics::ModelFormat::kUrdf) {
    kinematics::BuiltModel out;
    out.errors.push_back(path +
                         ": URDF models are not in this build (firmware build: TOML and VRML models; convert it on "
                         "a host with `arkin model convert " +
                         path + " --out robot.toml`)");
    return out;
  }
  return kinematics::load_model(path);
}

render::LoadReport load_other_mesh(const std::string& path, render::MeshSetBuilder& /*builder*/,
                                   std::uint16_t /*body*/) {
  render::LoadReport report;
  report.error = path + ": this mesh format is not in this build (firmware build: VRML97 and STL meshes)";
  return report;
}

robot_meshes::LoadOptions mesh_options() {
  return {};
}

loop::RobotLoaders host_loaders() {
  loop::RobotLoaders loaders;
  loaders.model = &load_model;
  return loaders;
}

}  // namespace arkin::robot_description
