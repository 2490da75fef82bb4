#include "firmware_like/loop/frame_dynamics.hpp"

#include <algorithm>
#include <cmath>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/spatial.hpp"

namespace arkin::loop {

namespace {

constexpr double kFilter = 0.5;  // weight of the newest difference
constexpr std::int64_t kMaxGapNs = 500'000'000;
constexpr double kPointStepS = 0.01;  // time step of the points' central differences

double limited(double value, double limit) noexcept {
  return std::clamp(value, -limit, limit);
}

// 1, 2 or 5 times a power of ten, the nearest at or above `value`.
double nice_ceiling(double value) noexcept {
  if (!(value > 0.0) || !std::isfinite(value)) return 1.0;
  const double decade = std::pow(10.0, std::floor(std::log10(value)));
  for (const double step : {1.0, 2.0, 5.0, 10.0}) {
    if (step * decade >= value * (1.0 - 1e-9)) return step * decade;
  }
  return 10.0 * decade;
}

// Positions of the tool and of every body's centre of mass at q (base frame), FK into `scratch`.
void points_at(const kinematics::RobotModel& robot, kinematics::KinData& scratch, const kinematics::JointVector& q,
               Eigen::Vector3d& tool, std::array<Eigen::Vector3d, limits::kMaxBodies>& com, int bodies) noexcept {
  (void)kinematics::forward_kinematics(robot, scratch, q);
  tool = scratch.T_world_tool.t;
  for (int b = 0; b < bodies; ++b) {
    com[static_cast<std::size_t>(b)] =
        kinematics::body_pose(robot, scratch, b) * robot.bodies[static_cast<std::size_t>(b)].inertia.com;
  }
}

}  // namespace

const char* to_string(TorqueSource source) noexcept {
  switch (source) {
    case TorqueSource::kComputed: return "computed";
    case TorqueSource::kTrajectory: return "trajectory";
    case TorqueSource::kFollower: return "follower";
  }
  return "computed";
}

void StreamDerivatives::update(const kinematics::RobotModel& robot, const kinematics::JointVector& q,
                               std::int64_t t_ns) noexcept {
  const int n = robot.dof;
  const bool usable = q.size() == n && q.allFinite();
  if (!usable || !primed_ || t_ns <= t_ns_ || t_ns - t_ns_ > kMaxGapNs) {
    // From rest: the first sample, or one that cannot be differenced.
    qd_.setZero(n);
    qdd_.setZero(n);
    if (usable) q_ = q;
    primed_ = usable;
    t_ns_ = t_ns;
    return;
  }
  const double dt = static_cast<double>(t_ns - t_ns_) * 1e-9;
  for (int i = 0; i < n; ++i) {
    const kinematics::DofLimits& l = robot.dof_limits[static_cast<std::size_t>(i)];
    const double rate = limited((q[i] - q_[i]) / dt, l.velocity);
    const double qd = qd_[i] + kFilter * (rate - qd_[i]);
    const double accel = limited((qd - qd_[i]) / dt, l.acceleration);
    qdd_[i] += kFilter * (accel - qdd_[i]);
    qd_[i] = qd;
  }
  q_ = q;
  t_ns_ = t_ns;
}

void compute_frame_dynamics(const kinematics::RobotModel& robot, kinematics::KinData& scratch,
                            const kinematics::JointVector& q, const kinematics::JointVector& qd,
                            const kinematics::JointVector& qdd, const kinematics::JointVector* tau_given,
                            TorqueSource given_source, FrameDynamics& out) noexcept {
  out.valid = false;
  const int n = robot.dof;
  if (q.size() != n || qd.size() != n || qdd.size() != n || !q.allFinite() || !qd.allFinite() || !qdd.allFinite()) {
    return;
  }
  out.q = q;
  out.qd = qd;
  out.qdd = qdd;
  out.bodies = static_cast<int>(std::min<std::size_t>(robot.bodies.size(), limits::kMaxBodies));

  // The points' motion: central differences of FK along the joints' own motion (exact to O(h^2) for q + qd h
  // + qdd h^2 / 2, one FK each side).
  std::array<Eigen::Vector3d, limits::kMaxBodies> com_minus{}, com_plus{};
  Eigen::Vector3d tool_minus, tool_plus;
  const double h = kPointStepS;
  const kinematics::JointVector step = qd * h, curve = qdd * (0.5 * h * h);
  points_at(robot, scratch, q - step + curve, tool_minus, com_minus, out.bodies);
  points_at(robot, scratch, q + step + curve, tool_plus, com_plus, out.bodies);
  std::array<Eigen::Vector3d, limits::kMaxBodies> com_now{};
  Eigen::Vector3d tool_now;
  points_at(robot, scratch, q, tool_now, com_now, out.bodies);  // last: scratch keeps the FK at q
  auto motion = [h](const Eigen::Vector3d& minus, const Eigen::Vector3d& now, const Eigen::Vector3d& plus) {
    return PointMotion{now, (plus - minus) / (2.0 * h), (plus - 2.0 * now + minus) / (h * h)};
  };
  out.tool = motion(tool_minus, tool_now, tool_plus);
  for (std::size_t b = 0; b < static_cast<std::size_t>(out.bodies); ++b) {
    out.com[b] = motion(com_minus[b], com_now[b], com_plus[b]);
  }
  // Where each joint is, from the FK at q (rnea() below only rewrites the dynamics scratch).
  out.joints = static_cast<int>(std::min<std::size_t>(robot.joints.size(), kinematics::kMaxSegments));
  for (std::size_t j = 0; j < static_cast<std::size_t>(out.joints); ++j) {
    const kinematics::Joint& joint = robot.joints[j];
    const Pose3& T = scratch.T_world_joint[static_cast<std::size_t>(joint.first_segment)];
    out.joint_origin[j] = T.t;
    out.joint_axis[j] = T.R * robot.segments[static_cast<std::size_t>(joint.first_segment)].axis;
  }
  std::array<Eigen::Matrix3d, kinematics::kMaxSegments> R_joint{};
  for (std::size_t j = 0; j < static_cast<std::size_t>(out.joints); ++j) {
    R_joint[j] = scratch.T_world_joint[static_cast<std::size_t>(robot.joints[j].last_segment)].R;
  }

  if (!kinematics::rnea(robot, scratch, q, qd, qdd)) return;
  out.tau = scratch.tau;
  const bool given = tau_given != nullptr && tau_given->size() == n && tau_given->allFinite();
  out.tau_source = given ? given_source : TorqueSource::kComputed;
  if (given) out.tau = *tau_given;
  for (std::size_t j = 0; j < static_cast<std::size_t>(out.joints); ++j) {
    const kinematics::Wrench w = kinematics::joint_reaction(robot, scratch, static_cast<int>(j));
    out.reaction[j] = {R_joint[j] * w.force, R_joint[j] * w.torque};
  }
  out.mount = {};
  for (std::size_t i = 0; i < robot.segments.size(); ++i) {
    if (robot.segments[i].parent >= 0) continue;
    const kinematics::Vector6 f = kinematics::spatial::force_to_parent(scratch.T_parent_axis[i], scratch.f[i]);
    out.mount.force += f.tail<3>();
    out.mount.torque += f.head<3>();
  }
  out.valid = true;
}

VectorScales vector_scales_for(const kinematics::RobotModel& robot, double reach_m) noexcept {
  double mass = 0.0;
  for (const kinematics::Body& body : robot.bodies) mass += body.inertia.mass;
  const double reach = reach_m > 0.05 && std::isfinite(reach_m) ? reach_m : 1.0;
  const double g = robot.gravity.norm() > 0.0 ? robot.gravity.norm() : 9.81;
  // A quarter of the reach for: 1 m/s, 10 m/s^2, the robot's weight, its weight at full reach.
  const double arrows_per_reach = 0.25 * reach / 0.1;  // 10 cm arrows in a quarter reach
  VectorScales s;
  s.velocity_per_10cm = nice_ceiling(1.0 / arrows_per_reach);
  s.acceleration_per_10cm = nice_ceiling(10.0 / arrows_per_reach);
  s.force_per_10cm = nice_ceiling(std::max(mass, 0.1) * g / arrows_per_reach);
  s.moment_per_10cm = nice_ceiling(std::max(mass, 0.1) * g * reach / arrows_per_reach);
  s.arc_radius_m = 0.06 * reach;
  return s;
}

}  // namespace arkin::loop
