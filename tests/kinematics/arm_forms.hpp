// The same arm written in several forms, for the tests that the closed-form structure is read from the axes'
// geometry and not from how the file writes the joints: standard DH tables, Universal Robots' ur_description
// style (xyz/rpy origins with offsets along the parallel axes; arm_tables.hpp), and any serial model rewritten with
// arbitrary joint frames (each joint frame turned by a random rotation and shifted along its axis, the body frames
// with it).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <string>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/model_toml.hpp"
#include "tests/kinematics/arm_tables.hpp"
#include "tests/kinematics/random_configurations.hpp"

namespace arkin::kinematics::testing {

inline RobotModel built_or_fail(const BuiltModel& built) {
  if (!built.model) {
    ADD_FAILURE() << built.error_text();
    return {};
  }
  return *built.model;
}

inline RobotModel from_toml(const std::string& text, const std::string& name) {
  return built_or_fail(load_model_string(text, name, ""));
}

// A random rotation (axis uniform on the sphere's box, angle in [-pi, pi]).
inline Eigen::Matrix3d random_rotation(Random& random) {
  Eigen::Vector3d axis;
  do {
    axis = Eigen::Vector3d(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
  } while (axis.norm() < 0.1);
  return axis_rotation(axis.normalized(), random.uniform(-3.14159, 3.14159));
}

// `m` (a serial chain of revolute and fixed joints) written anew as xyz/rpy joints with arbitrary joint frames: each
// joint frame J_j is replaced by J_j Y_j, Y_j a random rotation and a random shift along the joint's axis (so the
// axis line stays), the child body frame becomes that joint frame, and every origin, axis, centre of mass, inertia
// and the tool move with the frames. Same arm, same q, same tool poses; nothing of the original parametrization left.
inline RobotModel rewritten_with_arbitrary_frames(const RobotModel& m, std::uint64_t seed) {
  Random random(seed);
  ModelDescription d;
  d.name = m.name + "_rewritten";
  d.gravity = m.gravity;
  std::vector<Pose3> change(m.bodies.size());  // new body frame in the old one
  const auto parent_change = [&](int body) {
    return body < 0 ? Pose3::identity() : change[static_cast<std::size_t>(body)];
  };
  for (const Joint& joint : m.joints) {
    const Segment& s = m.segments[static_cast<std::size_t>(joint.first_segment)];
    Pose3 Y;
    Y.R = random_rotation(random);
    Y.t = s.motion == SegmentMotion::kFixed
              ? Eigen::Vector3d(random.uniform(-0.2, 0.2), random.uniform(-0.2, 0.2), random.uniform(-0.2, 0.2))
              : Eigen::Vector3d(s.axis * random.uniform(-0.2, 0.2));
    JointDescription jd;
    jd.name = joint.name;
    jd.type = joint.type;
    jd.parent = joint.parent_body < 0 ? "world" : m.bodies[static_cast<std::size_t>(joint.parent_body)].name;
    jd.child = m.bodies[static_cast<std::size_t>(joint.child_body)].name;
    jd.T_parent_joint = parent_change(joint.parent_body).inverse() * s.T_parent_joint * Y;
    jd.axis = Y.R.transpose() * s.axis;
    for (int k = 0; k < joint.dof_count; ++k)
      jd.limits.push_back(m.dof_limits[static_cast<std::size_t>(joint.first_dof + k)]);
    change[static_cast<std::size_t>(joint.child_body)] = s.T_joint_child.inverse() * Y;
    d.joints.push_back(jd);
  }
  for (std::size_t b = 0; b < m.bodies.size(); ++b) {
    const Body& body = m.bodies[b];
    BodyDescription bd;
    bd.name = body.name;
    bd.inertia.mass = body.inertia.mass;
    bd.inertia.com = change[b].inverse() * body.inertia.com;
    bd.inertia.inertia = change[b].R.transpose() * body.inertia.inertia * change[b].R;
    d.bodies.push_back(bd);
  }
  d.tool_body = m.bodies[static_cast<std::size_t>(m.tool_body)].name;
  d.T_body_tool = change[static_cast<std::size_t>(m.tool_body)].inverse() * m.T_body_tool;
  return built_or_fail(build_model(d));
}

}  // namespace arkin::kinematics::testing
