// A pose in a TOML file, read through config::Reader (start-up only):
//   { translation = [x, y, z], rpy_deg = [roll, pitch, yaw] }   metres; degrees, R = Rz(yaw) Ry(pitch) Rx(roll)
//   { translation = [x, y, z], quaternion = [w, x, y, z] }      unit quaternion
// Both keys optional (identity); errors (unknown keys, both rotations, a non-unit quaternion) go to the reader.
// Shared by the scene file and the board file so both accept the same pose syntax.
#pragma once

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "base/config/reader.hpp"
#include "base/pose.hpp"

namespace arkin::config {

inline Pose3 read_pose_table(const Reader& table) {
  table.reject_unknown_keys({"translation", "rpy_deg", "quaternion"});
  const std::vector<double> t =
      table.has("translation") ? table.numbers("translation", 3) : std::vector<double>{0, 0, 0};
  Pose3 pose = Pose3::translation(Eigen::Vector3d(t[0], t[1], t[2]));
  if (table.has("rpy_deg") && table.has("quaternion")) {
    table.error("quaternion", "give either rpy_deg or quaternion, not both");
    return pose;
  }
  if (table.has("quaternion")) {
    const std::vector<double> q = table.numbers("quaternion", 4);
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (std::abs(norm - 1.0) > 1e-3) {
      table.error("quaternion", "expected a unit quaternion [w, x, y, z], got norm " + std::to_string(norm));
      return pose;
    }
    pose.R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  } else if (table.has("rpy_deg")) {
    const std::vector<double> rpy = table.numbers("rpy_deg", 3);
    const double k = std::numbers::pi / 180.0;
    pose.R = (Eigen::AngleAxisd(rpy[2] * k, Eigen::Vector3d::UnitZ()) *
              Eigen::AngleAxisd(rpy[1] * k, Eigen::Vector3d::UnitY()) *
              Eigen::AngleAxisd(rpy[0] * k, Eigen::Vector3d::UnitX()))
                 .toRotationMatrix();
  }
  return pose;
}

}  // namespace arkin::config
