#include "kinematics/model_file.hpp"

#include "kinematics/model_toml.hpp"

namespace arkin::kinematics {

BuiltModel load_model_file(const std::string& path, const UrdfOptions& urdf) {
  return model_file_format(path) == ModelFormat::kUrdf ? import_urdf(path, urdf) : load_model(path);
}

UrdfDescription describe_model_file(const std::string& path, const UrdfOptions& urdf) {
  if (model_file_format(path) == ModelFormat::kUrdf) return describe_urdf(path, urdf);
  UrdfDescription out;
  out.errors.push_back(path + ": not a URDF file (a TOML model needs no conversion)");
  return out;
}

}  // namespace arkin::kinematics
