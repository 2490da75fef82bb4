// The arm's dynamics every frame, for the overlays and the per-frame telemetry: joint rates and accelerations
// (the replay's, or estimated from the stream of joint targets), and from them, by RNEA, the joint torques,
// the reaction wrench at every joint and at the mount, and the velocity and acceleration of the tool and of
// every link's centre of mass. Fixed size, no heap, bounded work (three FK passes and one RNEA a frame).
#pragma once

#include <array>
#include <cstdint>

#include "kinematics/dynamics.hpp"
#include "kinematics/kin_data.hpp"
#include "kinematics/robot_model.hpp"

namespace arkin::loop {

// A point's motion in the robot's base frame.
struct PointMotion {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // m/s^2
};

// Where the joint torques come from: computed by RNEA from the joint motion, the replay trajectory's own
// columns, or the dynamic follower's motors (firmware_like/loop/dynamic_follower.hpp).
enum class TorqueSource : std::uint8_t { kComputed, kTrajectory, kFollower };
const char* to_string(TorqueSource source) noexcept;

struct FrameDynamics {
  bool valid = false;
  kinematics::JointVector q, qd, qdd;  // what the values below belong to
  kinematics::JointVector tau;         // N m | N: see tau_source
  TorqueSource tau_source = TorqueSource::kComputed;
  // Per joint of the model (kinematics::RobotModel::joints): the wrench the parent applies to the child
  // through the joint, in the base frame, about the joint origin; where the joint is and its first axis.
  std::array<kinematics::Wrench, kinematics::kMaxSegments> reaction{};
  std::array<Eigen::Vector3d, kinematics::kMaxSegments> joint_origin{};
  std::array<Eigen::Vector3d, kinematics::kMaxSegments> joint_axis{};
  int joints = 0;
  // What the mount applies to the robot (base frame, about the base origin): holds its weight when at rest.
  kinematics::Wrench mount;
  PointMotion tool;
  std::array<PointMotion, limits::kMaxBodies> com{};  // each body's centre of mass
  int bodies = 0;
};

// The rates and accelerations of a stream of joint targets, one sample a frame: backward differences,
// low-passed (the stream steps at the camera's rate, not smoothly), limited to the model's velocity and
// acceleration limits (what the drives would do with a jump: an IK branch change). A gap over 0.5 s, a
// repeated or earlier time, or a non-finite sample starts the estimate again from rest.
class StreamDerivatives {
 public:
  void update(const kinematics::RobotModel& robot, const kinematics::JointVector& q, std::int64_t t_ns) noexcept;
  [[nodiscard]] const kinematics::JointVector& qd() const noexcept { return qd_; }
  [[nodiscard]] const kinematics::JointVector& qdd() const noexcept { return qdd_; }

 private:
  kinematics::JointVector q_, qd_, qdd_;
  std::int64_t t_ns_ = 0;
  bool primed_ = false;
};

// The dynamics at (q, qd, qdd); `tau_given` (null: none; from `given_source`) replaces RNEA's joint torques in
// out.tau, the reactions stay RNEA's. `scratch` is overwritten. A non-finite input or an RNEA error leaves
// out.valid false.
void compute_frame_dynamics(const kinematics::RobotModel& robot, kinematics::KinData& scratch,
                            const kinematics::JointVector& q, const kinematics::JointVector& qd,
                            const kinematics::JointVector& qdd, const kinematics::JointVector* tau_given,
                            TorqueSource given_source, FrameDynamics& out) noexcept;

// How long the overlay's vectors are drawn: the arrows' length per unit (m per m/s, per m/s^2, per N, per
// N m), set once per run from the robot's size and weight, so a value looks the same in every frame; and the
// values a 10 cm arrow stands for (rounded to 1, 2 or 5 times a power of ten), for the legend.
struct VectorScales {
  double velocity_per_10cm = 0.5, acceleration_per_10cm = 5.0, force_per_10cm = 100.0, moment_per_10cm = 20.0;
  double arc_radius_m = 0.04;  // the torque arcs' radius
  [[nodiscard]] static double metres(double value, double per_10cm) noexcept { return 0.1 * value / per_10cm; }
};
VectorScales vector_scales_for(const kinematics::RobotModel& robot, double reach_m) noexcept;

}  // namespace arkin::loop
