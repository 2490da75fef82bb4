// Spatial (6D) algebra in Featherstone's convention, written out for speed: motion vectors
// [omega; v], force vectors [n; f], both about the origin of the frame they are expressed in.
// A Pose3 T_parent_child relates the frames (child origin t and axes R in parent coordinates).
#pragma once

#include "base/pose.hpp"
#include "kinematics/joint_vector.hpp"
#include "kinematics/robot_model.hpp"

namespace arkin::kinematics::spatial {

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) noexcept {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Motion vector from parent to child coordinates.
inline Vector6 motion_to_child(const Pose3& T, const Vector6& m) noexcept {
  Vector6 out;
  const Eigen::Vector3d w = m.head<3>();
  out.head<3>() = T.R.transpose() * w;
  out.tail<3>() = T.R.transpose() * (m.tail<3>() - T.t.cross(w));
  return out;
}

// Force vector from child to parent coordinates.
inline Vector6 force_to_parent(const Pose3& T, const Vector6& f) noexcept {
  Vector6 out;
  const Eigen::Vector3d force = T.R * f.tail<3>();
  out.head<3>() = T.R * f.head<3>() + T.t.cross(force);
  out.tail<3>() = force;
  return out;
}

// Motion cross product v x m.
inline Vector6 cross_motion(const Vector6& v, const Vector6& m) noexcept {
  Vector6 out;
  const Eigen::Vector3d w = v.head<3>();
  out.head<3>() = w.cross(m.head<3>());
  out.tail<3>() = w.cross(m.tail<3>()) + v.tail<3>().cross(m.head<3>());
  return out;
}

// Force cross product v x* f.
inline Vector6 cross_force(const Vector6& v, const Vector6& f) noexcept {
  Vector6 out;
  const Eigen::Vector3d w = v.head<3>();
  out.head<3>() = w.cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  out.tail<3>() = w.cross(f.tail<3>());
  return out;
}

// Rigid-body inertia of a segment times a motion vector (momentum about the child origin).
inline Vector6 inertia_times(const Segment& s, const Vector6& v) noexcept {
  Vector6 out;
  const Eigen::Vector3d w = v.head<3>();
  const Eigen::Vector3d lin = v.tail<3>();
  out.head<3>() = s.inertia_origin * w + s.first_moment.cross(lin);
  out.tail<3>() = s.mass * lin - s.first_moment.cross(w);
  return out;
}

inline Matrix6 inertia_matrix(const Segment& s) noexcept {
  Matrix6 I;
  const Eigen::Matrix3d H = skew(s.first_moment);
  I << s.inertia_origin, H, H.transpose(), s.mass * Eigen::Matrix3d::Identity();
  return I;
}

// 6x6 motion transform parent -> child; its transpose maps forces child -> parent.
inline Matrix6 motion_transform(const Pose3& T) noexcept {
  Matrix6 X;
  const Eigen::Matrix3d Rt = T.R.transpose();
  X << Rt, Eigen::Matrix3d::Zero(), -Rt * skew(T.t), Rt;
  return X;
}

}  // namespace arkin::kinematics::spatial
