// The frame's dynamics against first principles: a robot at rest hangs its weight on the mount and its joints
// carry gravity's torques, the points move as the Jacobian says, the stream's rates follow a ramp and stop at
// the joints' limits, and the arrow scales are round numbers.
#include "firmware_like/loop/frame_dynamics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/jacobian.hpp"
#include "kinematics/model_toml.hpp"
#include "tests/firmware_like/seed_arm_model.hpp"

namespace {

using namespace arkin;
using namespace arkin::loop;

using arkin::testing_models::seed_arm;

double total_mass(const kinematics::RobotModel& robot) {
  double mass = 0.0;
  for (const kinematics::Body& b : robot.bodies) mass += b.inertia.mass;
  return mass;
}

TEST(FrameDynamics, AtRestTheMountHoldsTheWeightAndTheJointsCarryGravitysTorques) {
  const kinematics::RobotModel robot = seed_arm();
  kinematics::KinData scratch, reference;
  FrameDynamics d;
  kinematics::JointVector q = robot.mid_limits(), zero = kinematics::JointVector::Zero(robot.dof);
  q[1] += 0.4;  // the shoulder out of the vertical: a real gravity torque
  compute_frame_dynamics(robot, scratch, q, zero, zero, nullptr, TorqueSource::kComputed, d);
  ASSERT_TRUE(d.valid);
  EXPECT_EQ(d.tau_source, TorqueSource::kComputed);
  const Eigen::Vector3d weight = total_mass(robot) * robot.gravity;
  EXPECT_NEAR((d.mount.force + weight).norm(), 0.0, 1e-9 * weight.norm());
  ASSERT_TRUE(kinematics::rnea(robot, reference, q, zero, zero));
  for (int i = 0; i < robot.dof; ++i) EXPECT_NEAR(d.tau[i], reference.tau[i], 1e-12) << i;
  EXPECT_GT(d.tau.cwiseAbs().maxCoeff(), 0.1);
  EXPECT_LT(d.tool.velocity.norm(), 1e-12);
  EXPECT_LT(d.tool.acceleration.norm(), 1e-9);
  // Each joint's reaction holds what hangs beyond it: the first joint (from the world) the whole weight, the
  // second all but the first body's.
  const double g = robot.gravity.norm();
  EXPECT_NEAR(d.reaction[0].force.norm(), total_mass(robot) * g, 1e-9);
  EXPECT_NEAR(d.reaction[1].force.norm(), (total_mass(robot) - robot.bodies[0].inertia.mass) * g, 1e-9);
  // The mount's moment balances the weight's moment about the base origin.
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  kinematics::KinData fk;
  (void)kinematics::forward_kinematics(robot, fk, q);
  for (std::size_t b = 0; b < robot.bodies.size(); ++b) {
    const Eigen::Vector3d com = kinematics::body_pose(robot, fk, static_cast<int>(b)) * robot.bodies[b].inertia.com;
    moment += com.cross(robot.bodies[b].inertia.mass * robot.gravity);
  }
  EXPECT_NEAR((d.mount.torque + moment).norm(), 0.0, 1e-9);
}

TEST(FrameDynamics, TheToolMovesAsTheJacobianSays) {
  const kinematics::RobotModel robot = seed_arm();
  kinematics::KinData scratch, data;
  FrameDynamics d;
  kinematics::JointVector q = robot.mid_limits(), qd(robot.dof), qdd = kinematics::JointVector::Zero(robot.dof);
  for (int i = 0; i < robot.dof; ++i) qd[i] = 0.3 - 0.1 * i;
  compute_frame_dynamics(robot, scratch, q, qd, qdd, nullptr, TorqueSource::kComputed, d);
  ASSERT_TRUE(d.valid);
  (void)kinematics::forward_kinematics(robot, data, q);
  kinematics::tool_jacobian(robot, data);
  const Eigen::Vector3d v = data.J.topRows(3) * qd;
  EXPECT_NEAR((d.tool.velocity - v).norm(), 0.0, 1e-4 * v.norm());
  EXPECT_NEAR((d.tool.position - data.T_world_tool.t).norm(), 0.0, 1e-12);
  // Moving joints with no joint acceleration still accelerate the tool (centripetal): not zero.
  EXPECT_GT(d.tool.acceleration.norm(), 1e-3);
}

TEST(FrameDynamics, TrajectoryTorquesAreShownAsTheTrajectorysAndNonFiniteInputIsRefused) {
  const kinematics::RobotModel robot = seed_arm();
  kinematics::KinData scratch;
  FrameDynamics d;
  const kinematics::JointVector q = robot.mid_limits(), zero = kinematics::JointVector::Zero(robot.dof);
  kinematics::JointVector tau = kinematics::JointVector::Constant(robot.dof, 1.25);
  compute_frame_dynamics(robot, scratch, q, zero, zero, &tau, TorqueSource::kTrajectory, d);
  ASSERT_TRUE(d.valid);
  EXPECT_EQ(d.tau_source, TorqueSource::kTrajectory);
  EXPECT_EQ(d.tau, tau);
  kinematics::JointVector bad = q;
  bad[2] = NAN;
  compute_frame_dynamics(robot, scratch, bad, zero, zero, nullptr, TorqueSource::kComputed, d);
  EXPECT_FALSE(d.valid);
}

TEST(StreamDerivatives, FollowsARampAndLimitsAJumpAndStartsAgainAfterAGap) {
  kinematics::RobotModel robot = seed_arm();
  StreamDerivatives s;
  const std::int64_t dt = 33'333'333;  // 30 frames a second
  kinematics::JointVector q = robot.mid_limits();
  const double rate = 0.2;  // rad/s on every joint
  for (int k = 0; k < 60; ++k) {
    s.update(robot, q + kinematics::JointVector::Constant(robot.dof, rate * k * dt * 1e-9), k * dt);
  }
  for (int i = 0; i < robot.dof; ++i) {
    EXPECT_NEAR(s.qd()[i], rate, 1e-6) << i;
    EXPECT_NEAR(s.qdd()[i], 0.0, 1e-4) << i;
  }
  // A jump (an IK branch change): the rate stops at the joint's velocity limit.
  for (int i = 0; i < robot.dof; ++i) robot.dof_limits[static_cast<std::size_t>(i)].velocity = 1.0;
  const kinematics::JointVector jumped = q + kinematics::JointVector::Constant(robot.dof, 3.0);
  s.update(robot, jumped, 60 * dt);
  for (int i = 0; i < robot.dof; ++i) EXPECT_LE(std::fabs(s.qd()[i]), 1.0 + 1e-12) << i;
  // Half a second without a sample, or a non-finite one: from rest again.
  s.update(robot, jumped, 60 * dt + 600'000'000);
  EXPECT_EQ(s.qd().cwiseAbs().maxCoeff(), 0.0);
  kinematics::JointVector bad = jumped;
  bad[0] = NAN;
  s.update(robot, bad, 61 * dt + 600'000'000);
  EXPECT_EQ(s.qd().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(s.qd().allFinite() && s.qdd().allFinite());
}

TEST(VectorScales, AreRoundNumbersThatGrowWithTheRobot) {
  const kinematics::RobotModel robot = seed_arm();
  auto round = [](double v) {
    const double mantissa = v / std::pow(10.0, std::floor(std::log10(v)));
    return std::fabs(mantissa - 1.0) < 1e-9 || std::fabs(mantissa - 2.0) < 1e-9 || std::fabs(mantissa - 5.0) < 1e-9;
  };
  const VectorScales small = vector_scales_for(robot, 0.5), big = vector_scales_for(robot, 2.0);
  for (const VectorScales& s : {small, big}) {
    EXPECT_TRUE(round(s.velocity_per_10cm)) << s.velocity_per_10cm;
    EXPECT_TRUE(round(s.acceleration_per_10cm)) << s.acceleration_per_10cm;
    EXPECT_TRUE(round(s.force_per_10cm)) << s.force_per_10cm;
    EXPECT_TRUE(round(s.moment_per_10cm)) << s.moment_per_10cm;
  }
  // A bigger robot draws the same value shorter: 10 cm stands for more.
  EXPECT_LT(big.velocity_per_10cm, small.velocity_per_10cm);
  EXPECT_GT(big.arc_radius_m, small.arc_radius_m);
  // The weight itself is drawn at most a quarter of the reach long.
  const double weight = total_mass(robot) * 9.81;
  EXPECT_LE(VectorScales::metres(weight, small.force_per_10cm), 0.25 * 0.5 + 1e-12);
}

}  // namespace
