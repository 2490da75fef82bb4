// The pre-computed simulation (the seed's first AR mode): a script drives the model's motors, a fixed-step
// integrator advances the dynamics, every step yields a TrajectorySample (written as CSV by
// trajectory_csv.hpp and replayed by the realtime loop). Script format: docs/KINEMATICS.md.
//
// Motors are torque sources per DOF: tau = tau_ff(t) + kp (q_ref(t) - q) + kd (qd_ref(t) - qd), saturated at
// the effort limits; tau_ff and q_ref are piecewise linear in time (held after the last key), qd_ref is
// the slope of q_ref. The model's viscous friction acts on top (forward_dynamics()).
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "kinematics/dynamics.hpp"
#include "kinematics/integrators.hpp"

namespace arkin::kinematics {

struct TimedJointValues {
  double t = 0.0;  // s
  JointVector values;
};

struct SimulationScript {
  Integrator integrator = Integrator::kRk4;
  JointVector q0;
  JointVector qd0;
  JointVector kp;                           // N m/rad; zero when the script has no PD motors
  JointVector kd;                           // N m s/rad
  std::vector<TimedJointValues> setpoints;  // q_ref keys, increasing t
  std::vector<TimedJointValues> torques;    // tau_ff keys, increasing t
  bool saturate = true;                     // clamp tau to +-effort limit
};

struct LoadedScript {
  std::optional<SimulationScript> script;
  std::vector<std::string> errors;  // "file:line: key: problem"
};
LoadedScript load_simulation_script(const std::string& path, const RobotModel& model);
LoadedScript load_simulation_script_string(const std::string& text, const std::string& display_name,
                                           const RobotModel& model);

struct TrajectorySample {
  double t = 0.0;               // s
  JointVector q, qd, qdd, tau;  // tau: motor torque applied (after saturation), friction excluded
  std::array<Wrench, limits::kMaxBodies> reactions{};  // per declared joint, see joint_reaction()
  Energy energy;
};

// Motor torque of the script at (t, q, qd) into tau. No allocation.
void motor_torque(const RobotModel& model, const SimulationScript& script, double t, const JointVector& q,
                  const JointVector& qd, JointVector& tau) noexcept;

// Runs steps = round(duration / dt) steps and emits steps + 1 samples (t = 0 ... duration). `on_sample`
// may return false to stop. `on_progress(fraction)` is called about every 1 %. Non-finite states stop the
// run with kInvalidArgument.
Status simulate(const RobotModel& model, KinData& data, const SimulationScript& script, double duration, double dt,
                const std::function<bool(const TrajectorySample&)>& on_sample,
                const std::function<void(double)>& on_progress = {});

}  // namespace arkin::kinematics
