// Pose3: a rigid transform (rotation + translation), metres and radians.
// Name poses after the frames they relate: T_cam_marker maps marker coordinates into camera coordinates,
// so T_cam_base = T_cam_marker * T_marker_base, and p_cam = T_cam_marker * p_marker.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace arkin {

struct Pose3 {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  static Pose3 identity() noexcept { return {}; }
  static Pose3 from_quaternion(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) noexcept {
    return {q.normalized().toRotationMatrix(), t};
  }
  // Rotation by `angle` (rad) about unit `axis`, then translation.
  static Pose3 from_axis_angle(const Eigen::Vector3d& axis, double angle, const Eigen::Vector3d& t) noexcept {
    return {Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix(), t};
  }
  static Pose3 translation(const Eigen::Vector3d& t) noexcept { return {Eigen::Matrix3d::Identity(), t}; }

  [[nodiscard]] Pose3 inverse() const noexcept { return {R.transpose(), -(R.transpose() * t)}; }
  [[nodiscard]] Eigen::Quaterniond quaternion() const noexcept { return Eigen::Quaterniond(R).normalized(); }
  [[nodiscard]] Eigen::Matrix4d matrix() const noexcept {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = R;
    m.topRightCorner<3, 1>() = t;
    return m;
  }
  [[nodiscard]] bool is_finite() const noexcept { return R.allFinite() && t.allFinite(); }

  friend Pose3 operator*(const Pose3& a, const Pose3& b) noexcept { return {a.R * b.R, a.R * b.t + a.t}; }
  friend Eigen::Vector3d operator*(const Pose3& a, const Eigen::Vector3d& p) noexcept { return a.R * p + a.t; }
};

// Angle (rad, in [0, pi]) of the rotation that takes a to b.
inline double rotation_angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) noexcept {
  const double c = ((a.transpose() * b).trace() - 1.0) * 0.5;
  return std::acos(c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c));
}

// Distance (m) between the origins of two poses.
inline double translation_distance(const Pose3& a, const Pose3& b) noexcept {
  return (a.t - b.t).norm();
}

// Re-orthonormalises R (after many compositions) through the quaternion.
inline Pose3 orthonormalized(const Pose3& pose) noexcept {
  return {Eigen::Quaterniond(pose.R).normalized().toRotationMatrix(), pose.t};
}

// The pose of a camera at `eye` looking at `target`, with `up` (world frame) pointing up on screen. Camera
// axes as OpenCV and the renderer: x right, y down, z forward. Returns T_cam_world. `up` must not be
// parallel to the viewing direction.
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

}  // namespace arkin
