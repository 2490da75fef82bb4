// Rigid multibody dynamics over the model's segment tree (Featherstone, "Rigid Body Dynamics
// Algorithms", 2008). Gravity is model.gravity (world, m/s^2). All vectors are model.dof long
// (rad, rad/s, rad/s^2 | m ...; N m | N). No allocation; a wrong size or a non-finite input returns
// kInvalidArgument and leaves the outputs unspecified.
#pragma once

#include "base/status.hpp"
#include "kinematics/kin_data.hpp"
#include "kinematics/robot_model.hpp"

namespace arkin::kinematics {

// The algorithms work in each segment's axis frame (see Segment in robot_model.hpp), where a DOF moves
// one spatial coordinate; data.v, data.a (aba) and data.f (rnea) are expressed there.

// Relative axis-frame transforms data.T_parent_axis at q (the first step of every algorithm below).
Status update_segment_transforms(const RobotModel& model, KinData& data, const JointVector& q) noexcept;

// Every algorithm includes the model's armature (rotor inertia) on the mass-matrix diagonal.

// Inverse dynamics (RNEA): tau = M(q) qdd + C(q, qd) qd + g(q) into data.tau. Also leaves data.f: the
// wrench each segment receives from its parent, in its axis frame, about that frame's origin.
Status rnea(const RobotModel& model, KinData& data, const JointVector& q, const JointVector& qd,
            const JointVector& qdd) noexcept;

// Joint-space mass matrix (CRBA) into data.M (dof x dof, symmetric positive definite).
Status crba(const RobotModel& model, KinData& data, const JointVector& q) noexcept;

// Forward dynamics (ABA): qdd for applied joint forces tau into data.qdd. No friction (see
// forward_dynamics). kInvalidArgument also when a DOF moves no mass (singular articulated inertia).
Status aba(const RobotModel& model, KinData& data, const JointVector& q, const JointVector& qd,
           const JointVector& tau) noexcept;

// ABA with the model's viscous friction: tau - damping .* qd.
Status forward_dynamics(const RobotModel& model, KinData& data, const JointVector& q, const JointVector& qd,
                        const JointVector& tau) noexcept;

// Wrench the parent applies to the child body of `joint` through the joint (constraint and actuation
// together; its component along the axis is the joint torque), expressed in the joint frame after its
// motion, about the joint origin. Needs data.f from rnea().
struct Wrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // N m
};
Wrench joint_reaction(const RobotModel& model, const KinData& data, int joint) noexcept;

// Kinetic energy 0.5 qd^T M qd and potential energy -sum m g . c (J), relative to the world origin.
struct Energy {
  double kinetic = 0.0;
  double potential = 0.0;
  [[nodiscard]] double total() const noexcept { return kinetic + potential; }
};
Energy energy(const RobotModel& model, KinData& data, const JointVector& q, const JointVector& qd) noexcept;

}  // namespace arkin::kinematics
