#include "firmware_like/pen/pivot_calibration.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace arkin::pen {
namespace {

void accumulate(const Pose3& T, double sign, Eigen::Matrix<double, 6, 6>* AtA, Eigen::Matrix<double, 6, 1>* Atb) {
  Eigen::Matrix<double, 3, 6> A;
  A.leftCols<3>() = T.R;
  A.rightCols<3>() = -Eigen::Matrix3d::Identity();
  *AtA += sign * (A.transpose() * A);
  *Atb += sign * (A.transpose() * (-T.t));
}

double residual(const Pose3& T, const Eigen::Vector3d& tip, const Eigen::Vector3d& pivot) {
  return (T.R * tip + T.t - pivot).norm();
}

}  // namespace

bool PivotCalibration::add(const Pose3& T_ref_pen) noexcept {
  if (!T_ref_pen.is_finite() || !poses_.push_back(T_ref_pen)) return false;
  accumulate(T_ref_pen, 1.0, &AtA_, &Atb_);
  return true;
}

void PivotCalibration::clear() noexcept {
  poses_.clear();
  AtA_.setZero();
  Atb_.setZero();
}

PivotResult PivotCalibration::solve(const PivotParams& params) const noexcept {
  PivotResult out;
  out.poses_used = static_cast<int>(poses_.size());
  if (out.poses_used < params.min_poses) {
    out.status = Status(StatusCode::kInvalidArgument, "too few pen poses for a pivot calibration");
    return out;
  }
  // Pass 1: every pose. Pass 2: without the poses far off the first solution (their terms are subtracted from the
  // normal equations, so no pose is touched twice).
  Eigen::Matrix<double, 6, 6> AtA = AtA_;
  Eigen::Matrix<double, 6, 1> Atb = Atb_;
  Eigen::Vector3d first_tip = Eigen::Vector3d::Zero(), first_pivot = Eigen::Vector3d::Zero();
  double limit = 1e300;
  for (int pass = 0; pass < 2; ++pass) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen(AtA, Eigen::EigenvaluesOnly);
    const double lo = eigen.eigenvalues()(0), hi = eigen.eigenvalues()(5);
    out.condition = lo > 0.0 ? hi / lo : 1e300;
    if (!(out.condition <= params.max_condition)) {
      out.status = Status(StatusCode::kOutOfRange,
                          "pivot calibration is badly conditioned: the pen did not rotate enough about its tip");
      return out;
    }
    const Eigen::Matrix<double, 6, 1> x = AtA.ldlt().solve(Atb);
    out.tip_pen = x.head<3>();
    out.pivot_ref = x.tail<3>();
    if (pass == 1) break;
    first_tip = out.tip_pen;
    first_pivot = out.pivot_ref;
    double sum_sq = 0.0;
    for (const Pose3& T : poses_) sum_sq += std::pow(residual(T, first_tip, first_pivot), 2);
    limit = std::max(params.outlier_factor * std::sqrt(sum_sq / static_cast<double>(poses_.size())),
                     params.outlier_floor_m);
    for (const Pose3& T : poses_) {
      if (residual(T, first_tip, first_pivot) > limit) {
        accumulate(T, -1.0, &AtA, &Atb);
        --out.poses_used;
      }
    }
    out.poses_rejected = static_cast<int>(poses_.size()) - out.poses_used;
    if (out.poses_used < params.min_poses) {
      out.status = Status(StatusCode::kOutOfRange, "too many pen poses disagree: the tip slipped or poses flipped");
      return out;
    }
  }
  // Statistics over the kept poses, with the final solution.
  double sum_sq = 0.0;
  for (const Pose3& T : poses_) {
    if (residual(T, first_tip, first_pivot) > limit) continue;
    const double r = residual(T, out.tip_pen, out.pivot_ref);
    sum_sq += r * r;
    out.max_residual_m = std::max(out.max_residual_m, r);
  }
  out.rms_m = std::sqrt(sum_sq / static_cast<double>(out.poses_used));
  if (!(out.rms_m <= params.max_rms_m)) {
    out.status =
        Status(StatusCode::kOutOfRange, "pivot calibration residual is too large (tip slipped or noisy poses)");
    return out;
  }
  out.status = Status::ok();
  return out;
}

}  // namespace arkin::pen
