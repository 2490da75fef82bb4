// Geometric Jacobian of the tool frame and manipulability.
//
// tool_jacobian: after forward_kinematics(model, data, q); fills data.J (6 x model.dof): rows
// [v (m/s); omega (rad/s)] of the tool frame origin in world coordinates per unit joint rate. DOFs not on
// the path to the tool have zero columns.
#pragma once

#include "kinematics/kin_data.hpp"
#include "kinematics/robot_model.hpp"

namespace arkin::kinematics {

void tool_jacobian(const RobotModel& model, KinData& data) noexcept;

// Yoshikawa manipulability sqrt(det(J J^T)) (sqrt(det(J^T J)) when dof < 6); 0 at singularities.
// Needs data.J from tool_jacobian().
double manipulability(const RobotModel& model, const KinData& data) noexcept;

}  // namespace arkin::kinematics
