// Placing a camera: the pose of a camera at `eye` looking at `target`, with `up` (world frame) pointing up
// on screen. Camera axes as OpenCV and the renderer: x right, y down, z forward. Returns T_cam_world.
// `up` must not be parallel to the viewing direction.
#pragma once

#include <Eigen/Geometry>

#include "base/pose.hpp"

namespace arkin::render {

inline Pose3 camera_looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                               const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ()) noexcept {
  const Eigen::Vector3d forward = (target - eye).normalized();
  const Eigen::Vector3d right = forward.cross(up).normalized();
  Pose3 T_world_cam;
  T_world_cam.R.col(0) = right;
  T_world_cam.R.col(1) = forward.cross(right);  // down
  T_world_cam.R.col(2) = forward;
  T_world_cam.t = eye;
  return T_world_cam.inverse();
}

}  // namespace arkin::render
