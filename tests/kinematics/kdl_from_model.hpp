// A KDL chain equivalent to the world -> tool path of a RobotModel (host-only: tests and benchmarks use KDL
// as the reference). Each segment becomes a fixed KDL segment for its origin (skipped when identity, as in
// DH models) and a jointed one whose tip is T_joint_child and which carries the body's inertia.
#pragma once

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <vector>

#include "kinematics/robot_model.hpp"

namespace arkin::kinematics::testing {

inline KDL::Frame to_kdl(const Pose3& T) {
  return KDL::Frame(
      KDL::Rotation(T.R(0, 0), T.R(0, 1), T.R(0, 2), T.R(1, 0), T.R(1, 1), T.R(1, 2), T.R(2, 0), T.R(2, 1), T.R(2, 2)),
      KDL::Vector(T.t.x(), T.t.y(), T.t.z()));
}

inline Pose3 from_kdl(const KDL::Frame& F) {
  Pose3 T;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.R(r, c) = F.M(r, c);
    T.t[r] = F.p[r];
  }
  return T;
}

inline KDL::RigidBodyInertia kdl_inertia(const Segment& s, const RobotModel& m) {
  if (s.body < 0) return KDL::RigidBodyInertia::Zero();
  const BodyInertia& b = m.bodies[static_cast<std::size_t>(s.body)].inertia;
  const Eigen::Matrix3d& I = b.inertia;
  return KDL::RigidBodyInertia(b.mass, KDL::Vector(b.com.x(), b.com.y(), b.com.z()),
                               KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
}

// The chain's joints are the model's DOFs on the tool path, in model order; the tool frame is the tip.
inline KDL::Chain kdl_chain(const RobotModel& m) {
  std::vector<int> path;
  for (int s = m.tool_segment; s >= 0; s = m.segments[static_cast<std::size_t>(s)].parent) path.insert(path.begin(), s);
  KDL::Chain chain;
  for (int si : path) {
    const Segment& s = m.segments[static_cast<std::size_t>(si)];
    const bool identity_origin = (s.T_parent_joint.matrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff() == 0.0;
    if (s.motion == SegmentMotion::kFixed) {
      chain.addSegment(
          KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(s.T_parent_joint * s.T_joint_child), kdl_inertia(s, m)));
      continue;
    }
    if (!identity_origin) chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(s.T_parent_joint)));
    const KDL::Vector axis(s.axis.x(), s.axis.y(), s.axis.z());
    const KDL::Joint joint = s.motion == SegmentMotion::kRevolute
                                 ? KDL::Joint(KDL::Vector::Zero(), axis, KDL::Joint::RotAxis)
                                 : KDL::Joint(KDL::Vector::Zero(), axis, KDL::Joint::TransAxis);
    chain.addSegment(KDL::Segment(joint, to_kdl(s.T_joint_child), kdl_inertia(s, m)));
  }
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(m.T_body_tool)));
  return chain;
}

}  // namespace arkin::kinematics::testing
