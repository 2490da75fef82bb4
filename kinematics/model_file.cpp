#include "kinematics/model_file.hpp"

#include <cctype>
#include <fstream>

#include "kinematics/model_toml.hpp"

namespace arkin::kinematics {

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  }
  return true;
}

}  // namespace

ModelFormat model_file_format(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char c = 0;
  int read = 0;
  while (in.get(c) && read < 4096) {
    ++read;
    const auto u = static_cast<unsigned char>(c);
    if (u == 0xEF || u == 0xBB || u == 0xBF || std::isspace(u)) continue;  // UTF-8 byte-order mark, blanks
    return c == '<' ? ModelFormat::kUrdf : ModelFormat::kToml;
  }
  return ends_with(path, ".urdf") || ends_with(path, ".xml") ? ModelFormat::kUrdf : ModelFormat::kToml;
}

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
