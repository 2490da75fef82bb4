// The demo scene for `arkin demo` and `arkin bench latency`: ./scenes/demo.toml from the repository root, else the
// shipped one (firmware_like/data_paths.hpp: installed, or the source tree of a program in its build tree).
#pragma once

#include <string>

#include "firmware_like/data_paths.hpp"

namespace arkin::cli {

inline std::string demo_scene_path() { return arkin::data::find("scenes/demo.toml"); }

}  // namespace arkin::cli
