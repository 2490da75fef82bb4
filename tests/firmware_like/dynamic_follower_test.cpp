// The dynamic follower behaves as the second-order system its gains describe: a step overshoots as its damping
// ratio says and settles on the target (gravity compensated), its torques never pass the effort limits, and its
// work per frame is bounded.
#include "firmware_like/loop/dynamic_follower.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "kinematics/model_toml.hpp"
#include "tests/firmware_like/seed_arm_model.hpp"

namespace {

using namespace arkin;
using namespace arkin::loop;

using arkin::testing_models::seed_arm;

struct StepResponse {
  double overshoot = 0.0;            // of the step, past the target
  double final_error = 0.0;          // rad, at the end
  double settle_s = 1e9;             // last time the error was over 2 % of the step
  double worst_torque_excess = 0.0;  // max |tau| - effort over the run
  bool saturated = false;
};

// Joint `joint` steps by `step` rad from mid-limits; 4 s at 30 frames a second, 4 ms integration steps.
StepResponse step_response(const kinematics::RobotModel& robot, const FollowerConfig& config, int joint, double step) {
  const FollowerGains gains = follower_gains(robot, config);
  kinematics::KinData scratch;
  DynamicFollower f;
  const kinematics::JointVector start = robot.mid_limits();
  kinematics::JointVector target = start;
  target[joint] += step;
  f.reset(start, 0);
  StepResponse r;
  const std::int64_t frame = 33'333'333;
  for (int k = 1; k <= 120; ++k) {
    f.advance(robot, gains, config, scratch, target, k * frame);
    const double error = f.q()[joint] - target[joint];
    r.overshoot = std::max(r.overshoot, (step > 0 ? error : -error) / std::fabs(step));
    if (std::fabs(error) > 0.02 * std::fabs(step)) r.settle_s = k * frame * 1e-9;
    for (int i = 0; i < robot.dof; ++i) {
      r.worst_torque_excess =
          std::max(r.worst_torque_excess, std::fabs(f.tau()[i]) - robot.dof_limits[static_cast<std::size_t>(i)].effort);
    }
    r.saturated = r.saturated || f.saturated_joints() != 0;
  }
  r.final_error = std::fabs(f.q()[joint] - target[joint]);
  return r;
}

TEST(DynamicFollower, AStepOvershootsAsTheDampingRatioSaysAndSettlesOnTheTarget) {
  const kinematics::RobotModel robot = seed_arm();
  FollowerConfig config;
  config.frequency_hz = 3.0;
  config.damping_ratio = 0.7;  // a second-order system overshoots 4.6 %
  const StepResponse damped = step_response(robot, config, 2, 0.3);
  EXPECT_GT(damped.overshoot, 0.0);
  EXPECT_LT(damped.overshoot, 0.12);
  EXPECT_LT(damped.final_error, 1e-3);  // gravity compensated: no droop
  EXPECT_LT(damped.settle_s, 1.0);      // 4 / (zeta w) = 0.3 s for the ideal system
  config.damping_ratio = 0.2;           // ... and the ideal one 53 % at 0.2
  const StepResponse ringing = step_response(robot, config, 2, 0.3);
  // Measured 26 %: the elbow's step also swings the joints coupled to it, whose own loops take some of it, and
  // the model's friction damps. Still several times the damped step's (measured 5.9 %, ideal 4.6 %).
  EXPECT_GT(ringing.overshoot, 0.15);
  EXPECT_GT(ringing.overshoot, 3.0 * damped.overshoot);
  EXPECT_GT(ringing.settle_s, damped.settle_s);
  // Without gravity compensation a loaded joint droops below its target.
  config.damping_ratio = 0.7;
  config.gravity_compensation = false;
  EXPECT_GT(step_response(robot, config, 1, 0.3).final_error, 1e-3);
}

TEST(DynamicFollower, TorquesStopAtTheEffortLimitsAndTheArmLags) {
  kinematics::RobotModel robot = seed_arm();
  FollowerConfig config;
  const StepResponse free = step_response(robot, config, 2, 0.6);
  for (auto& l : robot.dof_limits) l.effort = 2.0;  // N m: less than the step asks for
  const StepResponse limited = step_response(robot, config, 2, 0.6);
  EXPECT_TRUE(limited.saturated);
  EXPECT_LE(limited.worst_torque_excess, 1e-12);
  EXPECT_GT(limited.settle_s, free.settle_s);
}

TEST(DynamicFollower, WorkPerFrameIsBoundedAndBadTargetsAreHeld) {
  const kinematics::RobotModel robot = seed_arm();
  FollowerConfig config;  // 4 ms steps
  const FollowerGains gains = follower_gains(robot, config);
  kinematics::KinData scratch;
  DynamicFollower f;
  const kinematics::JointVector q = robot.mid_limits();
  f.reset(q, 0);
  int steps = 0;
  for (int k = 1; k <= 30; ++k) steps += f.advance(robot, gains, config, scratch, q, k * 33'333'333LL);
  EXPECT_EQ(steps, 999'999'990 / 4'000'000);  // every whole step of the second, the rest carried
  // A ten-second gap: at most kMaxFollowerSteps, the rest counted as cut.
  EXPECT_EQ(f.advance(robot, gains, config, scratch, q, 10'999'999'990LL), kMaxFollowerSteps);
  EXPECT_EQ(f.steps_cut(), 2500u - static_cast<std::uint64_t>(kMaxFollowerSteps));
  kinematics::JointVector bad = q;
  bad[1] = NAN;
  const kinematics::JointVector before = f.q();
  EXPECT_EQ(f.advance(robot, gains, config, scratch, bad, 11'100'000'000LL), 0);
  EXPECT_EQ(f.q(), before);
  EXPECT_TRUE(f.q().allFinite());
}

}  // namespace
