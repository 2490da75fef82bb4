// Gauss-Newton refinement of a 6-DOF camera pose from N known 3-D points and their undistorted normalised image
// coordinates (x/z, y/z). Shared by the single-marker refinement (4 corners, pose_ippe.hpp) and the board fit
// (every corner of every used marker, board_pose.hpp).
//
// Points in the model frame (metres), T_cam_model maps them into the camera (OpenCV: x right, y down, z forward).
// Fixed iteration count; a step that does not lower the error ends the iterations (never worse than the input).
// No heap, no exceptions.
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "base/pose.hpp"

namespace arkin::vision {

// Sum over the points of the squared normalised-coordinate error; 1e30 when a point is behind the camera.
double normalized_points_error_sq(const Eigen::Vector3d* points_model, const Eigen::Vector2d* normalized,
                                  std::size_t count, const Pose3& T_cam_model) noexcept;

// The refined pose. `count` >= 3 non-collinear points (fewer or a singular system: the input is returned).
Pose3 refine_pose_from_points(const Eigen::Vector3d* points_model, const Eigen::Vector2d* normalized, std::size_t count,
                              const Pose3& T_cam_model, int iterations) noexcept;

}  // namespace arkin::vision
