// Pivot calibration of a tracked pen: the user pivots the pen's tip on one fixed point while the camera sees the
// pen's marker; every pose T_ref_pen (pen marker frame -> a reference frame in which the pivot point is fixed:
// the camera, or the world marker) satisfies
//     R_i p_tip + t_i = p_pivot      <=>      [R_i  -I] [p_tip; p_pivot] = -t_i
// so the tip offset p_tip (pen marker frame, metres) and the pivot p_pivot (reference frame, metres) are the linear
// least-squares solution over all poses (algebraic pivot calibration, e.g. Yaniv, "Which pivot calibration?",
// SPIE 2015).
//
// Per pose: add() accumulates the 6x6 normal equations and keeps the pose in fixed storage (no heap, O(1));
// solve() (once, at the end) solves them, computes every pose's residual ||R_i p_tip + t_i - p_pivot||, drops the
// poses far off the first fit (a flipped marker pose, a slipped tip) and solves again on the rest. It refuses
// (status not ok, message says why) with too few poses, too little rotation (a badly conditioned system), or an
// RMS residual above the limit.
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "base/pose.hpp"
#include "base/static_vector.hpp"
#include "base/status.hpp"

namespace arkin::pen {

inline constexpr std::size_t kMaxPivotPoses = 2048;

struct PivotParams {
  int min_poses = 50;
  double max_rms_m = 0.0015;      // refuse above this RMS residual (after outlier rejection)
  double max_condition = 2000.0;  // refuse above this condition number of the normal matrix (too little rotation)
  double outlier_factor = 3.0;    // poses with residual > max(outlier_factor * RMS, outlier_floor_m) are dropped
  double outlier_floor_m = 0.002;
};

struct PivotResult {
  Status status = Status(StatusCode::kNotFound, "no solve yet");
  Eigen::Vector3d tip_pen = Eigen::Vector3d::Zero();    // tip in the pen marker frame, metres
  Eigen::Vector3d pivot_ref = Eigen::Vector3d::Zero();  // pivot point in the reference frame, metres
  double rms_m = 0.0;                                   // residual RMS over the poses kept
  double max_residual_m = 0.0;                          // largest residual over the poses kept
  double condition = 0.0;                               // of the normal matrix (eigenvalue ratio)
  int poses_used = 0;
  int poses_rejected = 0;
  [[nodiscard]] bool ok() const noexcept { return status.is_ok(); }
};

class PivotCalibration {
 public:
  // False (pose ignored) when the storage is full or the pose is not finite.
  bool add(const Pose3& T_ref_pen) noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return poses_.size(); }
  void clear() noexcept;
  [[nodiscard]] PivotResult solve(const PivotParams& params = {}) const noexcept;

 private:
  StaticVector<Pose3, kMaxPivotPoses> poses_;
  Eigen::Matrix<double, 6, 6> AtA_ = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> Atb_ = Eigen::Matrix<double, 6, 1>::Zero();
};

}  // namespace arkin::pen
