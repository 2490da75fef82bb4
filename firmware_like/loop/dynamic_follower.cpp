#include "firmware_like/loop/dynamic_follower.hpp"

#include <algorithm>
#include <cmath>

namespace arkin::loop {

FollowerGains follower_gains(const kinematics::RobotModel& robot, const FollowerConfig& config) {
  FollowerGains g;
  g.kp.setZero(robot.dof);
  g.kd.setZero(robot.dof);
  kinematics::KinData data;
  const double w = 2.0 * 3.141592653589793 * config.frequency_hz;
  if (!kinematics::crba(robot, data, robot.mid_limits())) return g;
  for (int i = 0; i < robot.dof; ++i) {
    const double m = std::max(data.M(i, i), 1e-6);
    g.kp[i] = m * w * w;
    g.kd[i] = 2.0 * config.damping_ratio * w * m;
  }
  return g;
}

void DynamicFollower::reset(const kinematics::JointVector& q, std::int64_t t_ns) noexcept {
  q_ = q;
  qd_.setZero(q.size());
  qdd_.setZero(q.size());
  tau_.setZero(q.size());
  t_ns_ = t_ns;
  carry_ns_ = 0;
  saturated_ = 0;
  started_ = true;
}

int DynamicFollower::advance(const kinematics::RobotModel& robot, const FollowerGains& gains,
                             const FollowerConfig& config, kinematics::KinData& scratch,
                             const kinematics::JointVector& q_target, std::int64_t t_ns) noexcept {
  const int n = robot.dof;
  if (q_target.size() != n || !q_target.allFinite()) return 0;  // holds where it is
  if (!started_ || t_ns < t_ns_) {
    reset(q_target, t_ns);
    return 0;
  }
  const std::int64_t step_ns = std::max<std::int64_t>(config.step_ns, 100'000);
  std::int64_t due = (t_ns - t_ns_ + carry_ns_) / step_ns;
  carry_ns_ = (t_ns - t_ns_ + carry_ns_) % step_ns;
  t_ns_ = t_ns;
  if (due > kMaxFollowerSteps) {
    steps_cut_ += static_cast<std::uint64_t>(due - kMaxFollowerSteps);
    due = kMaxFollowerSteps;
  }
  const double dt = static_cast<double>(step_ns) * 1e-9;
  const kinematics::JointVector zero = kinematics::JointVector::Zero(n);
  int steps = 0;
  for (; steps < due; ++steps) {
    // PD towards the target, plus the gravity the arm would hold at rest here; saturated at the effort limits.
    if (config.gravity_compensation) {
      if (!kinematics::rnea(robot, scratch, q_, zero, zero)) break;
      tau_ = scratch.tau;
    } else {
      tau_.setZero(n);
    }
    saturated_ = 0;
    for (int i = 0; i < n; ++i) {
      const kinematics::DofLimits& l = robot.dof_limits[static_cast<std::size_t>(i)];
      const double wanted = tau_[i] + gains.kp[i] * (q_target[i] - q_[i]) - gains.kd[i] * qd_[i];
      tau_[i] = std::clamp(wanted, -l.effort, l.effort);  // a model without limits has 1e9
      if (std::fabs(wanted) > l.effort) saturated_ |= 1u << i;
    }
    if (!kinematics::forward_dynamics(robot, scratch, q_, qd_, tau_) || !scratch.qdd.allFinite()) break;
    qdd_ = scratch.qdd;
    qd_ += dt * qdd_;
    q_ += dt * qd_;
    // The joint stops: at a limit its rate into the limit is lost.
    for (int i = 0; i < n; ++i) {
      const kinematics::DofLimits& l = robot.dof_limits[static_cast<std::size_t>(i)];
      if (q_[i] < l.lower || q_[i] > l.upper) {
        q_[i] = std::clamp(q_[i], l.lower, l.upper);
        qd_[i] = 0.0;
      }
    }
  }
  if (!q_.allFinite() || !qd_.allFinite()) {
    // A diverged integration (it should not happen with these gains at the CAN rate): start again at the target.
    ++restarts_;
    reset(q_target, t_ns);
  }
  return steps;
}

}  // namespace arkin::loop
