#include "kinematics/forward_kinematics.hpp"

#include <array>
#include <cmath>

#include "kinematics/sin_cos.hpp"

namespace arkin::kinematics {

namespace {

// Rotations and poses written out in scalars, element by element, into their destination. Eigen's 3 x 3 products
// and copies move two doubles at a time, a column of three as a pair and a single, and the copies in other pairs
// than the products: a pair load that straddles two stores waits for a failed store forwarding, and the chain of
// frames waits with it. (This file is compiled without GCC's vectorizers, which would pack these loops the same
// way: kinematics/CMakeLists.txt.) The sums are Eigen's, in its order, so the values are the same.

// out = A * Rz for the Rodrigues matrix of the z axis, [c -s 0; s c 0; 0 0 c + (1 - c)], with the same rounding as
// the full product: the zero terms add nothing, so only two columns mix.
void times_rotation_about_z(const Eigen::Matrix3d& A, const SinCos& sc, Eigen::Matrix3d& out) noexcept {
  const double c = sc.cos;
  const double s = sc.sin;
  const double c2 = c + (1.0 - c);
  for (int r = 0; r < 3; ++r) {
    const double a0 = A(r, 0), a1 = A(r, 1);
    out(r, 0) = a0 * c + a1 * s;
    out(r, 1) = a1 * c - a0 * s;
    out(r, 2) = A(r, 2) * c2;
  }
}

// out = A * B (out is neither).
void rotation_product(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B, Eigen::Matrix3d& out) noexcept {
  for (int j = 0; j < 3; ++j) {
    const double b0 = B(0, j), b1 = B(1, j), b2 = B(2, j);
    for (int r = 0; r < 3; ++r) out(r, j) = A(r, 0) * b0 + A(r, 1) * b1 + A(r, 2) * b2;
  }
}

// out = A * p + t (out is not p).
void point_moved(const Eigen::Matrix3d& A, const Eigen::Vector3d& p, const Eigen::Vector3d& t,
                 Eigen::Vector3d& out) noexcept {
  const double p0 = p[0], p1 = p[1], p2 = p[2];
  for (int r = 0; r < 3; ++r) out[r] = A(r, 0) * p0 + A(r, 1) * p1 + A(r, 2) * p2 + t[r];
}

void copy_pose(const Pose3& from, Pose3& to) noexcept {
  for (int k = 0; k < 9; ++k) to.R(k) = from.R(k);
  for (int k = 0; k < 3; ++k) to.t[k] = from.t[k];
}

void copy_point(const Eigen::Vector3d& from, Eigen::Vector3d& to) noexcept {
  for (int k = 0; k < 3; ++k) to[k] = from[k];
}

// out = a * b (out is neither).
void pose_product(const Pose3& a, const Pose3& b, Pose3& out) noexcept {
  rotation_product(a.R, b.R, out.R);
  point_moved(a.R, b.t, a.t, out.t);
}

// Rodrigues, written out: Eigen's AngleAxis normalises the axis again, which it already is.
// R = c I + s [k]x + (1 - c) k k^T.
void axis_rotation(const Eigen::Vector3d& axis, const SinCos& sc, Eigen::Matrix3d& R) noexcept {
  const double s = sc.sin;
  const double c = sc.cos;
  const double v = 1.0 - c;
  const double x = axis.x(), y = axis.y(), z = axis.z();
  R(0, 0) = c + v * x * x, R(0, 1) = v * x * y - s * z, R(0, 2) = v * x * z + s * y;
  R(1, 0) = v * x * y + s * z, R(1, 1) = c + v * y * y, R(1, 2) = v * y * z - s * x;
  R(2, 0) = v * x * z - s * y, R(2, 1) = v * y * z + s * x, R(2, 2) = c + v * z * z;
}

// The joint frame in its parent's at `value` (sc: its sine and cosine, unused unless revolute), into out.
void joint_frame_at(const Segment& s, double value, const SinCos& sc, Pose3& out) noexcept {
  const Pose3& origin = s.T_parent_joint;
  switch (s.motion) {
    case SegmentMotion::kFixed: copy_pose(origin, out); return;
    case SegmentMotion::kPrismatic: {
      const Eigen::Vector3d shift = s.axis * value;
      copy_pose(origin, out);
      point_moved(origin.R, shift, origin.t, out.t);
      return;
    }
    case SegmentMotion::kRevolute: break;
  }
  copy_point(origin.t, out.t);
  if (s.unturned_origin) {
    axis_rotation(s.axis, sc, out.R);
  } else if (s.z_axis) {
    times_rotation_about_z(origin.R, sc, out.R);
  } else {
    Eigen::Matrix3d turn;
    axis_rotation(s.axis, sc, turn);
    rotation_product(origin.R, turn, out.R);
  }
}

}  // namespace

Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& axis, double angle) noexcept {
  Eigen::Matrix3d R;
  axis_rotation(axis, sin_cos(angle), R);
  return R;
}

Status forward_kinematics(const RobotModel& model, KinData& data, const JointVector& q) noexcept {
  if (q.size() != model.dof) return {StatusCode::kInvalidArgument, "forward_kinematics: q has the wrong size"};
  if (!q.allFinite()) return {StatusCode::kInvalidArgument, "forward_kinematics: q is not finite"};
  // Every sine and cosine first: they do not depend on each other, so their polynomial chains overlap
  // instead of each waiting inside the frame chain.
  std::array<SinCos, kMaxDof> turns;
  sin_cos_each(q.data(), model.dof, turns.data());
  // Products land in place: a returned Pose3 is built on the stack and copied, and the next segment's
  // reads of a copy made in other widths wait for store forwarding.
  for (std::size_t i = 0; i < model.segments.size(); ++i) {
    const Segment& s = model.segments[i];
    const double value = s.dof >= 0 ? q[s.dof] : 0.0;
    const SinCos& sc = s.dof >= 0 ? turns[static_cast<std::size_t>(s.dof)] : turns[0];
    Pose3& T_world_joint = data.T_world_joint[i];
    if (s.parent < 0) {
      joint_frame_at(s, value, sc, T_world_joint);
    } else {
      const Pose3& T_world_parent = data.T_world_child[static_cast<std::size_t>(s.parent)];
      if (s.z_axis && s.identity_origin) {  // DH joints: the parent frame turned about its z
        times_rotation_about_z(T_world_parent.R, sc, T_world_joint.R);
        copy_point(T_world_parent.t, T_world_joint.t);
      } else if (s.z_axis && s.motion == SegmentMotion::kRevolute) {  // URDF-style: z axis in a rotated origin
        // Written out, not joint_frame_at + pose_product: the frame's round trip through a local cost Panda's FK
        // 15 % (162 -> 187 ns).
        Eigen::Matrix3d R_parent_joint;
        times_rotation_about_z(s.T_parent_joint.R, sc, R_parent_joint);
        rotation_product(T_world_parent.R, R_parent_joint, T_world_joint.R);
        point_moved(T_world_parent.R, s.T_parent_joint.t, T_world_parent.t, T_world_joint.t);
      } else {
        Pose3 frame;
        joint_frame_at(s, value, sc, frame);
        pose_product(T_world_parent, frame, T_world_joint);
      }
    }
    Pose3& T_world_child = data.T_world_child[i];
    if (s.identity_tip) {
      copy_pose(T_world_joint, T_world_child);
    } else {
      pose_product(T_world_joint, s.T_joint_child, T_world_child);
    }
  }
  pose_product(data.T_world_child[static_cast<std::size_t>(model.tool_segment)], model.T_body_tool, data.T_world_tool);
  return Status::ok();
}

Pose3 tool_pose(const RobotModel& model, KinData& data, const JointVector& q) noexcept {
  (void)forward_kinematics(model, data, q);
  return data.T_world_tool;
}

}  // namespace arkin::kinematics
