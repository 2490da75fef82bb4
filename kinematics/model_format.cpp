#include "kinematics/model_format.hpp"

#include <cctype>
#include <fstream>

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

}  // namespace arkin::kinematics
