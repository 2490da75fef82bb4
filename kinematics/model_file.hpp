// The one way a command or the loop opens a robot model file: the native TOML (docs/KINEMATICS.md) or a URDF,
// picked by content (a file whose first non-blank character is '<' is XML) and, for empty or unreadable files,
// by extension. Host only (target arkin::kinematics_urdf: urdfdom). Start-up only.
#pragma once

#include <string>

#include "kinematics/robot_model.hpp"
#include "kinematics/urdf_import.hpp"

namespace arkin::kinematics {

enum class ModelFormat : std::uint8_t { kToml, kUrdf };

// kUrdf when the file starts (after blanks and a byte-order mark) with '<', or cannot be read and ends in
// .urdf / .xml; kToml otherwise.
ModelFormat model_file_format(const std::string& path);

// Loads either format; `urdf` carries the package path and tool link for URDF files (ignored for TOML).
BuiltModel load_model_file(const std::string& path, const UrdfOptions& urdf = {});

// The description of either format before build_model(), for `arkin model convert`.
UrdfDescription describe_model_file(const std::string& path, const UrdfOptions& urdf = {});

}  // namespace arkin::kinematics
