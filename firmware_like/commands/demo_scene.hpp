// The demo scene for `arkin demo` and `arkin bench latency`: ./scenes/demo.toml from the repository root,
// else the one in the source tree the program was built from.
#pragma once

#include <filesystem>
#include <string>

namespace arkin::cli {

inline std::string demo_scene_path() {
  if (std::filesystem::exists("scenes/demo.toml")) return "scenes/demo.toml";
  return std::string(ARKIN_SOURCE_DIR) + "/scenes/demo.toml";
}

}  // namespace arkin::cli
