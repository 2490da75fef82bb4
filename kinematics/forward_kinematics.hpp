// Forward kinematics: every segment frame and the tool frame in the world, for joint values q.
//
// q: model.dof values (rad | m). Results land in data.T_world_child (body frames, what the renderer
// draws: body b is at data.T_world_child[model.bodies[b].segment]), data.T_world_joint and
// data.T_world_tool. No allocation. Returns kInvalidArgument for a wrong size or a non-finite q.
#pragma once

#include "base/status.hpp"
#include "kinematics/kin_data.hpp"
#include "kinematics/robot_model.hpp"

namespace arkin::kinematics {

Status forward_kinematics(const RobotModel& model, KinData& data, const JointVector& q) noexcept;

// The tool pose only (same work as forward_kinematics, convenience for IK and tests).
Pose3 tool_pose(const RobotModel& model, KinData& data, const JointVector& q) noexcept;

// Pose of a body's frame after forward_kinematics().
inline const Pose3& body_pose(const RobotModel& model, const KinData& data, int body) noexcept {
  return data.T_world_child[static_cast<std::size_t>(model.bodies[static_cast<std::size_t>(body)].segment)];
}

// Rotation by `angle` (rad) about a unit axis.
Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& axis, double angle) noexcept;

}  // namespace arkin::kinematics
