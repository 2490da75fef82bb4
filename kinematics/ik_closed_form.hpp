// Closed-form inverse kinematics for 6-DOF arms of two structures, every branch enumerated:
//  - spherical wrist (seed arm, PUMA 560): axis 1 perpendicular to axis 2, axes 2 and 3 parallel, axes
//    4, 5, 6 through one point. Solved in product-of-exponentials form from the model's zero pose, so
//    any such geometry (offsets included) works, not only DH tables.
//  - UR type (UR3/5/10): axis 1 meets axis 2 at a right angle, axes 2, 3, 4 parallel, axis 5 meets axes 4 and 6 at
//    right angles. Solved on the equivalent standard DH chain (alpha [pi/2, 0, 0, pi/2, -pi/2, 0]) built on the axes.
// Both structures are read from the joint axes at q = 0 (lines), not from how the model writes its joints (DH,
// xyz/rpy, URDF), and verified (FK round trips) when the model is built: model.closed_form.
//
// Branch labels: bit 0 shoulder (the two solutions for q1), bit 1 elbow (q3 sign), bit 2 wrist (q5 sign),
// so labels 0..7; branch_name() spells them. Targets: T_world_tool, world frame, m.
#pragma once

#include <cmath>
#include <numbers>

#include "kinematics/ik_result.hpp"
#include "kinematics/ik_workspace.hpp"
#include "kinematics/robot_model.hpp"

namespace arkin::kinematics {

// Every branch (<= 8) for the target, raw (not yet wrapped): ws.branches. `q_prev` supplies the values
// kept where the solution is a continuum (wrist / shoulder singularities). Returns false when the position
// or orientation is out of reach; branches then reach the nearest reachable pose. `singularity` gets
// IkSingularity bits. Requires model.closed_form != kNone.
bool closed_form_branches(const RobotModel& model, IkWorkspace& ws, const Pose3& T_world_tool,
                          const JointVector& q_prev, std::uint8_t& singularity) noexcept;

// The branch nearest to q_prev (cost sum_i w_i (q_i - q_prev_i)^2, w = `weights`, or all 1 when it is
// empty), after wrapping every revolute DOF by 2 pi into its limits; branches outside the limits are
// filtered out. ws.branches keeps all branches with their wrapped values and within_limits flags.
IkResult solve_closed_form(const RobotModel& model, IkWorkspace& ws, const Pose3& T_world_tool,
                           const JointVector& q_prev, const JointVector& weights = JointVector()) noexcept;

// "shoulder+ elbow+ wrist+" style name of a label (static string).
const char* branch_name(std::uint8_t label) noexcept;

// The turn count of wrap_into_limits when the quick test there fails.
bool wrap_into_limits_by_turns(double& q, double lower, double upper, double near) noexcept;

// Wraps q by multiples of 2 pi into [lower, upper], nearest to `near`; false when no multiple fits.
inline bool wrap_into_limits(double& q, double lower, double upper, double near) noexcept {
  // The common case first, with no branch on the data before it (a random target's joints give the branch predictor
  // coin tosses): the turn count nearest to `near`, rounded by adding 1.5 * 2^52, puts q inside the limits. Every
  // numerical IK step (near = q: no turn) and most closed-form branches end here; the rest, and absurd turn counts,
  // take the clamped count of wrap_into_limits_by_turns.
  constexpr double kInverseTwoPi = 0.5 / std::numbers::pi;
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  constexpr double kRoundingShift = 6755399441055744.0;
  const double turns = ((near - q) * kInverseTwoPi + kRoundingShift) - kRoundingShift;
  const double wrapped = q + turns * kTwoPi;
  if (wrapped >= lower && wrapped <= upper && std::abs(turns) < 1e9) {
    q = wrapped;
    return true;
  }
  return wrap_into_limits_by_turns(q, lower, upper, near);
}

// Build time: sets model.closed_form and its geometry when the structure is present and verified.
void detect_closed_form(RobotModel& model);

}  // namespace arkin::kinematics
