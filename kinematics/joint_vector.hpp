// Fixed-capacity linear-algebra types of the kinematics module.
//
// Sizes are dynamic (the model's DOF count) but storage is inline with capacity limits::kMaxJoints, so
// nothing here ever touches the heap. Joint values are rad (revolute) or m (prismatic), in the model's
// DOF order (a spherical joint contributes three consecutive DOFs, in its Euler sequence).
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "base/limits.hpp"

namespace arkin::kinematics {

inline constexpr int kMaxDof = static_cast<int>(limits::kMaxJoints);
// Internal segments: every body, plus two massless intermediate frames per spherical joint.
inline constexpr std::size_t kMaxSegments = limits::kMaxBodies + limits::kMaxJoints;

using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxDof, 1>;
using JointMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxDof, kMaxDof>;
// Geometric Jacobian, rows [v (m/s); omega (rad/s)] of the reference point, columns = DOFs.
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxDof>;
// Spatial vectors, Featherstone order: motion [omega; v], force [torque n; force f].
using Vector6 = Eigen::Matrix<double, 6, 1>;

}  // namespace arkin::kinematics
