// Writes a ModelDescription as the native TOML model (docs/KINEMATICS.md), e.g. a URDF's (`arkin model
// convert`). Start-up / tool code: allocates. Numbers with 17 significant digits, so that the file loads
// back to the same doubles and the same FK; rotations as rpy (R = Rz Ry Rx, URDF's convention). Visual
// file names are written relative to `out_folder` (where the file will live) when they can be.
#pragma once

#include <string>

#include "kinematics/robot_model.hpp"

namespace arkin::kinematics {

std::string model_toml_text(const ModelDescription& description, const std::string& out_folder);

// roll, pitch, yaw with R = Rz(yaw) Ry(pitch) Rx(roll), pitch in [-pi/2, pi/2].
Eigen::Vector3d rpy_of(const Eigen::Matrix3d& R);

}  // namespace arkin::kinematics
