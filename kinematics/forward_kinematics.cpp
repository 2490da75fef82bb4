#include "kinematics/forward_kinematics.hpp"

#include <array>
#include <cmath>

#include "kinematics/sin_cos.hpp"

namespace arkin::kinematics {

namespace {

// A * Rz for the Rodrigues matrix of the z axis, [c -s 0; s c 0; 0 0 c + (1 - c)], with the same
// rounding as the full product: the zero terms add nothing, so only two columns mix.
Eigen::Matrix3d times_rotation_about_z(const Eigen::Matrix3d& A, const SinCos& sc) noexcept {
  const double c = sc.cos;
  const double s = sc.sin;
  Eigen::Matrix3d out;
  out.col(0) = A.col(0) * c + A.col(1) * s;
  out.col(1) = A.col(1) * c - A.col(0) * s;
  out.col(2) = A.col(2) * (c + (1.0 - c));
  return out;
}

// Rodrigues, written out: Eigen's AngleAxis normalises the axis again, which it already is.
// R = c I + s [k]x + (1 - c) k k^T.
Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& axis, const SinCos& sc) noexcept {
  const double s = sc.sin;
  const double c = sc.cos;
  const double v = 1.0 - c;
  const double x = axis.x(), y = axis.y(), z = axis.z();
  Eigen::Matrix3d R;
  R << c + v * x * x, v * x * y - s * z, v * x * z + s * y, v * x * y + s * z, c + v * y * y, v * y * z - s * x,
      v * x * z - s * y, v * y * z + s * x, c + v * z * z;
  return R;
}

// sc: the sine and cosine of value (unused unless revolute).
Pose3 joint_motion_at(const Segment& segment, double value, const SinCos& sc) noexcept {
  switch (segment.motion) {
    case SegmentMotion::kRevolute: return {axis_rotation(segment.axis, sc), Eigen::Vector3d::Zero()};
    case SegmentMotion::kPrismatic: return Pose3::translation(segment.axis * value);
    case SegmentMotion::kFixed: break;
  }
  return Pose3::identity();
}

Pose3 joint_frame_at(const Segment& s, double value, const SinCos& sc) noexcept {
  if (s.motion == SegmentMotion::kFixed) return s.T_parent_joint;
  if (s.z_axis && !s.identity_origin) return {times_rotation_about_z(s.T_parent_joint.R, sc), s.T_parent_joint.t};
  Pose3 motion = joint_motion_at(s, value, sc);
  if (s.identity_origin) return motion;
  if (s.motion == SegmentMotion::kRevolute) return {s.T_parent_joint.R * motion.R, s.T_parent_joint.t};
  return s.T_parent_joint * motion;
}

}  // namespace

Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& axis, double angle) noexcept {
  return axis_rotation(axis, sin_cos(angle));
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
      T_world_joint = joint_frame_at(s, value, sc);
    } else {
      const Pose3& T_world_parent = data.T_world_child[static_cast<std::size_t>(s.parent)];
      if (s.z_axis && s.identity_origin) {  // DH joints: the parent frame turned about its z
        T_world_joint.R = times_rotation_about_z(T_world_parent.R, sc);
        T_world_joint.t = T_world_parent.t;
      } else if (s.z_axis && s.motion == SegmentMotion::kRevolute) {  // URDF-style: z axis in a rotated origin
        const Eigen::Matrix3d R_parent_joint = times_rotation_about_z(s.T_parent_joint.R, sc);
        T_world_joint.R.noalias() = T_world_parent.R * R_parent_joint;
        T_world_joint.t.noalias() = T_world_parent.R * s.T_parent_joint.t;
        T_world_joint.t += T_world_parent.t;
      } else {
        T_world_joint = T_world_parent * joint_frame_at(s, value, sc);
      }
    }
    Pose3& T_world_child = data.T_world_child[i];
    if (s.identity_tip) {
      T_world_child = T_world_joint;
    } else {
      T_world_child.R.noalias() = T_world_joint.R * s.T_joint_child.R;
      T_world_child.t = T_world_joint.R * s.T_joint_child.t + T_world_joint.t;
    }
  }
  data.T_world_tool = data.T_world_child[static_cast<std::size_t>(model.tool_segment)] * model.T_body_tool;
  return Status::ok();
}

Pose3 tool_pose(const RobotModel& model, KinData& data, const JointVector& q) noexcept {
  (void)forward_kinematics(model, data, q);
  return data.T_world_tool;
}

}  // namespace arkin::kinematics
