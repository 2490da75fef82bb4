// What an inverse-kinematics call returns. Joint values are always finite, whatever the status.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "kinematics/joint_vector.hpp"

namespace arkin::kinematics {

enum class IkStatus : std::uint8_t {
  kOk = 0,            // q reaches the target within tolerance and respects the limits
  kOutOfReach,        // no branch reaches the target, with or without limits: q (inside the limits) goes nearest it,
                      // position_error_m and rotation_error_rad are q's (how far beyond the reach, at best)
  kAllOutsideLimits,  // branches reach the target, but every one violates a joint limit: q is the previous solution
                      // (or the seed), the errors are its own
  kInvalidTarget,     // NaN / infinite / non-rotation target or seed: q is the previous solution
  kNoSolver,          // the model has no closed-form structure
  kNotConverged,      // numerical IK: the fixed budget ran out; q is the best iterate found
};
const char* to_string(IkStatus status) noexcept;

// Singularity flags of a closed-form solve.
enum IkSingularity : std::uint8_t {
  kSingularNone = 0,
  kSingularWrist = 1,     // wrist axes aligned: q4 (spherical wrist) / q6 (UR) kept from the previous solution
  kSingularShoulder = 2,  // wrist centre on axis 1: q1 kept from the previous solution (UR: reported only)
  kSingularElbow = 4,     // arm stretched: the elbow branches coincide
};

// Angle (rad) of the rotation between a and b, accurate near 0 (acos of the trace is not: ~1e-8 floor).
inline double rotation_error_rad(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) noexcept {
  const Eigen::Matrix3d d = a.transpose() * b;
  const double s = 0.5 * Eigen::Vector3d(d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1)).norm();
  const double c = 0.5 * (d.trace() - 1.0);
  return std::atan2(s, c);
}

struct IkResult {
  IkStatus status = IkStatus::kInvalidTarget;
  JointVector q;
  std::uint8_t branch = 0;       // closed form: label of the chosen branch (see branch_name())
  std::uint8_t singularity = 0;  // IkSingularity bits
  int branches_valid = 0;        // closed form: branches inside the limits
  int iterations = 0;            // numerical: iterations used (all attempts)
  int attempts = 0;              // numerical: restarts used + 1
  double position_error_m = 0.0;
  double rotation_error_rad = 0.0;
  [[nodiscard]] bool ok() const noexcept { return status == IkStatus::kOk; }
};

}  // namespace arkin::kinematics
