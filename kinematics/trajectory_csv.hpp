// The trajectory CSV of `arkin simulate` (format: docs/KINEMATICS.md, "Trajectory CSV").
// One header line, then one row per sample:
//   t, q1..qn, qd1..qdn, qdd1..qdn, tau1..taun, then per declared joint J (model order)
//   J_fx, J_fy, J_fz, J_tx, J_ty, J_tz, then kinetic_j, potential_j
// SI units (s, rad | m, N, N m, J), '.' decimal point, 17 significant digits (exact round trip).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "kinematics/simulation.hpp"

namespace arkin::kinematics {

std::string trajectory_header(const RobotModel& model);
// Appends one row (with '\n') to `out`.
void append_trajectory_row(const RobotModel& model, const TrajectorySample& sample, std::string& out);

// Start-up reader for replay, through the one trajectory reader (base/trajectory_table.hpp: finite numbers, t
// increasing, file:line: column named): the header starts with t,q1..qn(,qd1..qdn) for the model's DOF count, and
// every q within the model's limits (an error, or clamped and counted with `clamp`).
struct Trajectory {
  std::vector<double> t;            // s, strictly increasing
  std::vector<JointVector> q;       // rad | m
  std::vector<JointVector> qd;      // empty when the file has no qd columns
  std::vector<JointVector> tau;     // empty when the file has no qdd + tau columns (as `arkin simulate` writes)
  std::size_t clamped = 0;          // positions clamped into the limits (with `clamp`)
  std::vector<std::string> errors;  // "file:line: problem"
};
Trajectory load_trajectory_csv(const std::string& path, const RobotModel& model, bool clamp = false);

}  // namespace arkin::kinematics
