// The dynamic follower: the arm as a simulated multibody driven towards the IK target by a PD law with
// gravity compensation, its torques saturated at the model's effort limits, integrated with ABA (the model's
// viscous friction included) at the CAN rate. The loop draws it as the robot against the kinematic ghost of the
// target, so the user sees what motors would do: lag, overshoot, effort saturation. It shows; it never
// commands: the CAN targets stay the IK's.
//
// Gains per joint from a natural frequency and damping ratio on the joint's own inertia (the mass matrix's
// diagonal at mid-limits, armature included): kp = m w^2, kd = 2 zeta w m. Fixed size, no heap; each frame
// integrates at most kMaxFollowerSteps steps (a longer gap is cut short and counted).
#pragma once

#include <cstdint>

#include "kinematics/dynamics.hpp"
#include "kinematics/kin_data.hpp"
#include "kinematics/robot_model.hpp"

namespace arkin::loop {

inline constexpr int kMaxFollowerSteps = 64;

struct FollowerConfig {
  bool enabled = false;
  double frequency_hz = 3.0;  // closed-loop natural frequency
  double damping_ratio = 0.7;
  bool gravity_compensation = true;
  std::int64_t step_ns = 4'000'000;  // the CAN period
};

struct FollowerGains {
  kinematics::JointVector kp, kd;  // N m / rad, N m s / rad (N / m, N s / m)
};
// Start-up (may not be called per frame: it runs CRBA once).
FollowerGains follower_gains(const kinematics::RobotModel& robot, const FollowerConfig& config);

class DynamicFollower {
 public:
  // Rest at q (the first target).
  void reset(const kinematics::JointVector& q, std::int64_t t_ns) noexcept;
  // Integrates from the last time to t_ns towards q_target (held over the interval). Returns the steps taken.
  int advance(const kinematics::RobotModel& robot, const FollowerGains& gains, const FollowerConfig& config,
              kinematics::KinData& scratch, const kinematics::JointVector& q_target, std::int64_t t_ns) noexcept;

  [[nodiscard]] bool started() const noexcept { return started_; }
  [[nodiscard]] const kinematics::JointVector& q() const noexcept { return q_; }
  [[nodiscard]] const kinematics::JointVector& qd() const noexcept { return qd_; }
  [[nodiscard]] const kinematics::JointVector& qdd() const noexcept { return qdd_; }
  [[nodiscard]] const kinematics::JointVector& tau() const noexcept { return tau_; }    // applied, saturated
  [[nodiscard]] std::uint32_t saturated_joints() const noexcept { return saturated_; }  // bit per DOF, last step
  [[nodiscard]] std::uint64_t steps_cut() const noexcept { return steps_cut_; }
  [[nodiscard]] std::uint64_t restarts() const noexcept { return restarts_; }

 private:
  kinematics::JointVector q_, qd_, qdd_, tau_;
  std::int64_t t_ns_ = 0;
  std::int64_t carry_ns_ = 0;  // time not yet integrated (less than one step)
  std::uint32_t saturated_ = 0;
  std::uint64_t steps_cut_ = 0, restarts_ = 0;
  bool started_ = false;
};

}  // namespace arkin::loop
