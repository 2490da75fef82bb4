#include "vision/point_pose_refine.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>

namespace arkin::vision {
namespace {

Eigen::Matrix3d rotation_exp(const Eigen::Vector3d& w) noexcept {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

}  // namespace

double normalized_points_error_sq(const Eigen::Vector3d* P, const Eigen::Vector2d* m, std::size_t count,
                                  const Pose3& T) noexcept {
  double e = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d q = T * P[i];
    if (q.z() <= 0.0) return 1e30;
    e += (Eigen::Vector2d(q.x() / q.z(), q.y() / q.z()) - m[i]).squaredNorm();
  }
  return e;
}

Pose3 refine_pose_from_points(const Eigen::Vector3d* P, const Eigen::Vector2d* m, std::size_t count, const Pose3& T_in,
                              int iterations) noexcept {
  if (count < 3) return T_in;
  Pose3 T = T_in;
  double err = normalized_points_error_sq(P, m, count, T);
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix<double, 6, 6> JtJ = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> Jtr = Eigen::Matrix<double, 6, 1>::Zero();
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3d q = T * P[i];
      const double iz = 1.0 / q.z();
      const Eigen::Vector2d r(q.x() * iz - m[i].x(), q.y() * iz - m[i].y());
      Eigen::Matrix<double, 2, 3> dproj;
      dproj << iz, 0.0, -q.x() * iz * iz, 0.0, iz, -q.y() * iz * iz;
      // Left perturbation: q' = exp(w) (q - t) + t + dt  -> dq/dw = -[q - t]x, dq/dt = I.
      const Eigen::Vector3d rq = q - T.t;
      Eigen::Matrix3d neg_skew;
      neg_skew << 0.0, rq.z(), -rq.y(), -rq.z(), 0.0, rq.x(), rq.y(), -rq.x(), 0.0;
      Eigen::Matrix<double, 2, 6> Ji;
      Ji.leftCols<3>() = dproj * neg_skew;
      Ji.rightCols<3>() = dproj;
      JtJ += Ji.transpose() * Ji;
      Jtr += Ji.transpose() * r;
    }
    JtJ.diagonal() *= 1.0 + 1e-6;  // a touch of Levenberg damping keeps near-singular systems finite
    const Eigen::Matrix<double, 6, 1> delta = -JtJ.ldlt().solve(Jtr);
    if (!delta.allFinite()) break;
    const Pose3 next = orthonormalized(Pose3{rotation_exp(delta.head<3>()) * T.R, T.t + delta.tail<3>()});
    const double next_err = normalized_points_error_sq(P, m, count, next);
    if (!(next_err < err)) break;
    T = next;
    err = next_err;
  }
  return T;
}

}  // namespace arkin::vision
