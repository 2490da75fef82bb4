// IkWorkspace: scratch of the inverse-kinematics solvers (closed form and numerical), allocated once.
#pragma once

#include <cstdint>

#include "base/limits.hpp"
#include "base/static_vector.hpp"
#include "kinematics/kin_data.hpp"

namespace arkin::kinematics {

// One closed-form branch. `label` bits: 1 = shoulder, 2 = elbow, 4 = wrist (see branch_name()).
struct IkBranch {
  JointVector q;  // wrapped into the limits nearest the previous solution when within_limits
  std::uint8_t label = 0;
  bool exact = false;          // reaches the target (false: a reach condition was clamped, nearest pose instead)
  bool within_limits = false;  // a candidate: inside the limits (and exact when any branch is)
};

struct IkWorkspace {
  KinData kin;
  StaticVector<IkBranch, limits::kMaxIkBranches> branches;
};

}  // namespace arkin::kinematics
