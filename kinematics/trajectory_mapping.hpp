// Results from other solvers: how another tool's CSV log (MuJoCo, Simscape, a test rig) maps onto the model, so
// that replay and `arkin can-stream` read it like `arkin simulate`'s own. A mapping file (TOML, docs/KINEMATICS.md
// "Results from other solvers") names the time column and its unit, the joints' columns by pattern ({joint}: the
// model's joint name, {dof}: the DOF's number in the joint, 1-based) or one by one, the angle, length and torque
// units, and a sign and offset per joint. Start-up only (allocates).
#pragma once

#include <string>
#include <vector>

#include "kinematics/robot_model.hpp"
#include "kinematics/trajectory_csv.hpp"

namespace arkin::kinematics {

struct DofColumns {
  std::string position, velocity, torque;  // column names in the log; velocity / torque may be empty
  double sign = 1.0;                       // model = sign * value * unit + offset
  double offset = 0.0;                     // rad | m, in the model's terms
  double position_scale = 1.0;             // the log's unit in SI (deg: pi/180, mm: 1e-3)
  double torque_scale = 1.0;               // N m | N per the log's unit
};

struct TrajectoryMapping {
  std::string file;
  std::string time = "t";
  double time_scale = 1.0;       // s per the log's time unit
  std::vector<DofColumns> dofs;  // one per DOF of the model, names resolved
};

// Reads the mapping and resolves its column names against the model's joints. "" on success, else the
// problems, one per line ("file:line: key: problem").
std::string load_trajectory_mapping(const std::string& path, const RobotModel& model, TrajectoryMapping& out);

// Reads `csv` through `mapping` into the model's SI terms. Positions outside the model's limits are an error
// naming the log's line, column and the limits in the log's units, or clamped and counted with `clamp`.
Trajectory load_mapped_trajectory(const std::string& csv, const TrajectoryMapping& mapping, const RobotModel& model,
                                  bool clamp = false);

}  // namespace arkin::kinematics
