// Which format a robot model file is in, by content: the native TOML or a URDF. Core (no urdfdom): the firmware
// build uses it to name a URDF it cannot read; kinematics/model_file.hpp (host) to pick the loader.
#pragma once

#include <cstdint>
#include <string>

namespace arkin::kinematics {

enum class ModelFormat : std::uint8_t { kToml, kUrdf };

// kUrdf when the file starts (after blanks and a byte-order mark) with '<', or cannot be read and ends in
// .urdf / .xml; kToml otherwise.
ModelFormat model_file_format(const std::string& path);

}  // namespace arkin::kinematics
