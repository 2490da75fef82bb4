#include "kinematics/forward_kinematics.hpp"

#include <cmath>

namespace arkin::kinematics {

Pose3 joint_motion(const Segment& segment, double value) noexcept {
  switch (segment.motion) {
    case SegmentMotion::kRevolute: {
      // Rodrigues, written out: Eigen's AngleAxis normalises the axis again, which it already is.
      // R = c I + s [k]x + (1 - c) k k^T.
      const double s = std::sin(value);
      const double c = std::cos(value);
      const double v = 1.0 - c;
      const double x = segment.axis.x(), y = segment.axis.y(), z = segment.axis.z();
      Pose3 T;
      T.R << c + v * x * x, v * x * y - s * z, v * x * z + s * y, v * x * y + s * z, c + v * y * y, v * y * z - s * x,
          v * x * z - s * y, v * y * z + s * x, c + v * z * z;
      return T;
    }
    case SegmentMotion::kPrismatic: return Pose3::translation(segment.axis * value);
    case SegmentMotion::kFixed: break;
  }
  return Pose3::identity();
}

Pose3 joint_frame(const Segment& s, double value) noexcept {
  if (s.motion == SegmentMotion::kFixed) return s.T_parent_joint;
  const Pose3 motion = joint_motion(s, value);
  if (s.identity_origin) return motion;
  if (s.motion == SegmentMotion::kRevolute) return {s.T_parent_joint.R * motion.R, s.T_parent_joint.t};
  return s.T_parent_joint * motion;
}

Status forward_kinematics(const RobotModel& model, KinData& data, const JointVector& q) noexcept {
  if (q.size() != model.dof) return {StatusCode::kInvalidArgument, "forward_kinematics: q has the wrong size"};
  if (!q.allFinite()) return {StatusCode::kInvalidArgument, "forward_kinematics: q is not finite"};
  for (std::size_t i = 0; i < model.segments.size(); ++i) {
    const Segment& s = model.segments[i];
    const double value = s.dof >= 0 ? q[s.dof] : 0.0;
    const Pose3 T_parent_joint = joint_frame(s, value);
    data.T_parent_child[i] = child_frame(s, T_parent_joint);
    if (s.parent < 0) {
      data.T_world_joint[i] = T_parent_joint;
    } else {
      data.T_world_joint[i] = data.T_world_child[static_cast<std::size_t>(s.parent)] * T_parent_joint;
    }
    data.T_world_child[i] = child_frame(s, data.T_world_joint[i]);
  }
  data.T_world_tool = data.T_world_child[static_cast<std::size_t>(model.tool_segment)] * model.T_body_tool;
  return Status::ok();
}

Pose3 tool_pose(const RobotModel& model, KinData& data, const JointVector& q) noexcept {
  (void)forward_kinematics(model, data, q);
  return data.T_world_tool;
}

}  // namespace arkin::kinematics
