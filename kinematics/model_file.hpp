// The one way a command or the loop opens a robot model file: the native TOML (docs/KINEMATICS.md) or a URDF,
// picked by content (a file whose first non-blank character is '<' is XML) and, for empty or unreadable files,
// by extension. Host only (target arkin::kinematics_urdf: urdfdom). Start-up only.
#pragma once

#include <string>

#include "kinematics/model_format.hpp"
#include "kinematics/robot_model.hpp"
#include "kinematics/urdf_import.hpp"

namespace arkin::kinematics {

// Loads either format; `urdf` carries the package path and tool link for URDF files (ignored for TOML).
BuiltModel load_model_file(const std::string& path, const UrdfOptions& urdf = {});

// The description of either format before build_model(), for `arkin model convert`.
UrdfDescription describe_model_file(const std::string& path, const UrdfOptions& urdf = {});

}  // namespace arkin::kinematics
