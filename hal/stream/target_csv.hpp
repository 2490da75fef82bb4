// Joint-target trajectories for `arkin can-stream`: a CSV with a header row whose first column is `t`
// (seconds) followed by q1..qn (rad) — what `arkin simulate` writes (further columns qd.., qdd.., tau..,
// reactions are ignored). Read by the one trajectory reader (base/trajectory_table.hpp: finite numbers, t
// increasing, file:line: column named). Loading is start-up (allocates); sampling is per cycle (no heap).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "base/trajectory_table.hpp"
#include "hal/safety/command_gate.hpp"

namespace arkin::hal {

struct TargetTrajectory {
  std::size_t joints = 0;
  std::vector<double> t_s;    // strictly increasing
  std::vector<JointArray> q;  // q[i][j], rad
};

// Empty string on success; else "file:line: problem". `joints`: the q columns required (q1..q_joints).
std::string load_target_csv(const std::string& path, std::size_t joints, TargetTrajectory& out);
std::string parse_target_csv(std::string_view text, const std::string& name, std::size_t joints, TargetTrajectory& out);
// From a table already read (and, by the caller, checked against the joints' limits: base/trajectory_table.hpp).
std::string from_table(const TrajectoryTable& table, std::size_t joints, TargetTrajectory& out);

// Linear interpolation at t_s (clamped to the first/last row). The cursor makes a forward-moving sample O(1).
struct TrajectoryCursor {
  std::size_t row = 0;
};
void sample_trajectory(const TargetTrajectory& trajectory, TrajectoryCursor& cursor, double t_s,
                       JointArray& out) noexcept;

}  // namespace arkin::hal
