// KinData: the per-robot workspace of every per-call kinematics and dynamics function.
// Allocated once (it is a plain fixed-size struct); the algorithms only write into it.
// Poses are world-frame; spatial quantities are in each segment's axis frame (see Segment), Featherstone's
// [angular; linear].
#pragma once

#include <array>

#include "base/pose.hpp"
#include "kinematics/joint_vector.hpp"
#include "kinematics/robot_model.hpp"
#include "kinematics/sin_cos.hpp"

namespace arkin::kinematics {

// An articulated-body inertia [A B; B^T C] in 3 x 3 blocks (A and C symmetric), about a frame's origin.
struct ArticulatedInertia {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
};

struct KinData {
  // forward_kinematics()
  std::array<Pose3, kMaxSegments> T_world_joint{};  // joint frame after motion (the axis lives here)
  std::array<Pose3, kMaxSegments> T_world_child{};  // segment child frame = body frame for body segments
  Pose3 T_world_tool;

  // tool_jacobian()
  Jacobian J;

  // Dynamics scratch, per segment, in the segments' axis frames (see Segment).
  std::array<Pose3, kMaxSegments> T_parent_axis{};    // axis frame after the motion, in the parent's axis frame
  std::array<SinCos, kMaxDof> turns{};                // sine and cosine of each DOF's value
  std::array<Vector6, kMaxSegments> v{};              // ABA: spatial velocity
  std::array<Vector6, kMaxSegments> a{};              // ABA: spatial acceleration (gravity as base acceleration)
  std::array<Vector6, kMaxSegments> c{};              // velocity-product acceleration
  std::array<Vector6, kMaxSegments> f{};              // RNEA: force transmitted from the parent into the segment
  std::array<ArticulatedInertia, kMaxSegments> IA{};  // ABA articulated inertia (after aba(): Ia - U U^T / D)
  std::array<RigidInertia, kMaxSegments> IC{};        // CRBA composite inertia
  std::array<Vector6, kMaxSegments> pA{};             // ABA bias force
  std::array<Vector6, kMaxSegments> U{};
  std::array<double, kMaxSegments> D{};
  std::array<double, kMaxSegments> u{};

  JointVector tau;  // rnea() output, N m | N
  JointVector qdd;  // aba() output
  JointMatrix M;    // crba() output
};

}  // namespace arkin::kinematics
