// Numerical inverse kinematics for any chain of <= limits::kMaxJoints DOFs: Levenberg-Marquardt on the
// 6D pose error (position m, rotation rad, world frame) with Nielsen's adaptive damping, joint limits
// kept by construction (projection onto the limit box plus an active set: a DOF pressed against its limit
// leaves the step, so the others still move and the limit never stalls the solve), a fixed iteration cap
// per attempt and a fixed restart schedule inside a fixed total budget: the Halton points of the limit box, the
// kIkSeedCandidates of the first kIkSeedTable whose tool poses (computed at model load) lie nearest the target first.
// No randomness: the same call gives bit-identical results. No allocation.
#pragma once

#include <array>
#include <memory>

#include "kinematics/ik_result.hpp"
#include "kinematics/ik_workspace.hpp"
#include "kinematics/robot_model.hpp"

namespace arkin::kinematics {

// Rad: the position weight of a chain 1 m long (NumericalIkOptions::position_weight).
inline constexpr double kPositionWeightLength = 8.5;

struct NumericalIkOptions {
  double tolerance_m = 1e-5;    // position error bound of success
  double tolerance_rad = 1e-5;  // rotation error bound of success
  // Rad per metre: how much a position error weighs against a rotation error in the least squares. At 10 a
  // 1 cm miss weighs like 0.1 rad; at 1 (metres = radians) the solver settles for the orientation first and
  // stalls more often a few cm off (measured: the 10,000-target solve rate of every shipped arm rose).
  // Not positive (the default): kPositionWeightLength / the chain's length (the sum of its joint offsets from the
  // world to the tool), so that the weight follows the arm's size: UR5 7.1, PUMA 560 8.4 (10 for every arm before;
  // general 6R arms of 2 m solve 95.5 -> 97.4 %, the shipped arms as before).
  double position_weight = 0.0;
  int iterations_per_attempt = 30;  // LM trial steps before restarting (more for an attempt that came close,
                                    // fewer for one that stalls far from the target)
  int max_attempts = 80;            // 1 from the seed + restarts
  // Trial steps over all attempts: the hard cap of one solve. 240 (1.6 M instructions at the cap, less than the
  // 180 steps of the code before its fixed-size linear algebra) solves 99.97 % / 99.77 % of the 10,000-target
  // UR5 / PUMA 560 protocol; 180 solved 99.89 % / 99.49 %, 120 99.41 % / 98.36 %.
  int max_iterations = 240;
};

// Solves T_world_tool from `seed` (brought into the limits: wrapped by turns on full-turn joints, else clamped).
// Status kOk, or kNotConverged with the best iterate, or kInvalidTarget (non-finite target / seed: q = mid-limits).
// iterations counts all attempts.
IkResult solve_numerical(const RobotModel& model, IkWorkspace& ws, const Pose3& T_world_tool, const JointVector& seed,
                         const NumericalIkOptions& options = {}) noexcept;

// Restart point k (k >= 1) of the fixed schedule: the k-th Halton point scaled into the limit box.
JointVector restart_point(const RobotModel& model, int k) noexcept;

// The tool poses of restart points 1 .. count (float: only to rank the points by their distance to a target).
// A solve whose seed attempt fails restarts first from the limits::kIkSeedCandidates points nearest the target
// (weighted position and rotation distance, the solver's own weight), then from the Halton points after the table.
struct IkSeedTable {
  struct Entry {
    std::array<float, 3> t;  // tool position, m
    std::array<float, 9> R;  // tool rotation, row-major
  };
  int count = 0;
  std::array<Entry, limits::kIkSeedTable> entries{};
};

// Computed once at model load (build_model): limits::kIkSeedTable forward kinematics, one allocation. Later changes
// of the model's limits keep the table (then only the ranking is off; the restart points follow the new limits).
std::shared_ptr<const IkSeedTable> build_ik_seed_table(const RobotModel& model);

}  // namespace arkin::kinematics
