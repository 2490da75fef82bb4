#include "vision/pose_ippe.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

#include "vision/homography.hpp"
#include "vision/point_pose_refine.hpp"

namespace arkin::vision {
namespace {

std::array<Eigen::Vector3d, 4> square_points(double side_m) noexcept {
  const double h = 0.5 * side_m;
  return {Eigen::Vector3d(-h, h, 0.0), Eigen::Vector3d(h, h, 0.0), Eigen::Vector3d(h, -h, 0.0),
          Eigen::Vector3d(-h, -h, 0.0)};
}

// Least-squares translation for a known rotation: (R P + t) parallel to the ray (x, y, 1) of each corner.
Eigen::Vector3d translation_for(const Eigen::Matrix3d& R, const std::array<Eigen::Vector3d, 4>& P,
                                const std::array<Eigen::Vector2d, 4>& m) noexcept {
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d q = R * P[i];
    // Rows: [1 0 -x] t = x q_z - q_x ; [0 1 -y] t = y q_z - q_y
    const Eigen::Vector3d r1(1.0, 0.0, -m[i].x()), r2(0.0, 1.0, -m[i].y());
    AtA += r1 * r1.transpose() + r2 * r2.transpose();
    Atb += r1 * (m[i].x() * q.z() - q.x()) + r2 * (m[i].y() * q.z() - q.y());
  }
  return AtA.ldlt().solve(Atb);
}

}  // namespace

double square_reprojection_error(const CameraIntrinsics& camera, const std::array<Eigen::Vector2d, 4>& corners_px,
                                 double side_m, const Pose3& T) noexcept {
  const std::array<Eigen::Vector3d, 4> P = square_points(side_m);
  double e = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d q = T * P[i];
    if (q.z() <= 0.0) return 1e30;
    e += (project(camera, q) - corners_px[i]).squaredNorm();
  }
  return std::sqrt(e / 4.0);
}

Status solve_square_pose(const CameraIntrinsics& camera, const std::array<Eigen::Vector2d, 4>& corners_px,
                         double side_m, SquarePoseSolutions* out) noexcept {
  if (!(side_m > 0.0) || !std::isfinite(side_m)) {
    return {StatusCode::kInvalidArgument, "solve_square_pose: side_m must be positive"};
  }
  std::array<Eigen::Vector2d, 4> m;
  for (int i = 0; i < 4; ++i) {
    if (!corners_px[i].allFinite()) return {StatusCode::kInvalidArgument, "solve_square_pose: non-finite corner"};
    m[i] = undistort_to_normalized(camera, corners_px[i]);
  }
  // Homography model plane -> normalised image: unit square -> corners, composed with (X, Y) -> (u, v).
  SquareHomography S;
  if (!square_to_quad(m, &S)) return {StatusCode::kInvalidArgument, "solve_square_pose: degenerate quad"};
  Eigen::Matrix3d Hu;
  Hu << S.a, S.b, S.c, S.d, S.e, S.f, S.g, S.h, 1.0;
  Eigen::Matrix3d unit_from_model;  // u = X / s + 1/2, v = -Y / s + 1/2
  unit_from_model << 1.0 / side_m, 0.0, 0.5, 0.0, -1.0 / side_m, 0.5, 0.0, 0.0, 1.0;
  Eigen::Matrix3d H = Hu * unit_from_model;
  if (std::abs(H(2, 2)) < 1e-15) return {StatusCode::kInvalidArgument, "solve_square_pose: degenerate homography"};
  H /= H(2, 2);
  // Jacobian of the homography at the model origin and the origin's image (p, q).
  const double p = H(0, 2), q = H(1, 2);
  Eigen::Matrix2d J;
  J << H(0, 0) - H(2, 0) * p, H(0, 1) - H(2, 1) * p, H(1, 0) - H(2, 0) * q, H(1, 1) - H(2, 1) * q;
  // Rv takes the camera's z axis onto the ray through the origin's image.
  const Eigen::Vector3d ray = Eigen::Vector3d(p, q, 1.0).normalized();
  const Eigen::Matrix3d Rv = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), ray).toRotationMatrix();
  Eigen::Matrix<double, 2, 3> proj;
  proj << 1.0, 0.0, -p, 0.0, 1.0, -q;
  const Eigen::Matrix2d B = proj * Rv.leftCols<2>();
  if (std::abs(B.determinant()) < 1e-15) return {StatusCode::kInvalidArgument, "solve_square_pose: degenerate"};
  const Eigen::Matrix2d A = B.inverse() * J;
  // Largest singular value of A.
  const Eigen::Matrix2d AAt = A * A.transpose();
  const double gamma =
      std::sqrt(0.5 * (AAt(0, 0) + AAt(1, 1) +
                       std::sqrt((AAt(0, 0) - AAt(1, 1)) * (AAt(0, 0) - AAt(1, 1)) + 4.0 * AAt(0, 1) * AAt(0, 1))));
  if (!(gamma > 1e-15)) return {StatusCode::kInvalidArgument, "solve_square_pose: degenerate Jacobian"};
  const Eigen::Matrix2d R22 = A / gamma;
  const Eigen::Matrix2d Hh = Eigen::Matrix2d::Identity() - R22.transpose() * R22;
  Eigen::Vector2d b(std::sqrt(std::max(0.0, Hh(0, 0))), std::sqrt(std::max(0.0, Hh(1, 1))));
  if (Hh(0, 1) < 0.0) b.y() = -b.y();
  const Eigen::Vector3d d =
      Eigen::Vector3d(R22(0, 0), R22(1, 0), b.x()).cross(Eigen::Vector3d(R22(0, 1), R22(1, 1), b.y()));
  const Eigen::Vector2d c = d.head<2>();
  const double a = d.z();
  Eigen::Matrix3d R1, R2;
  R1 << R22(0, 0), R22(0, 1), c.x(), R22(1, 0), R22(1, 1), c.y(), b.x(), b.y(), a;
  R2 << R22(0, 0), R22(0, 1), -c.x(), R22(1, 0), R22(1, 1), -c.y(), -b.x(), -b.y(), a;
  R1 = Rv * R1;
  R2 = Rv * R2;
  const std::array<Eigen::Vector3d, 4> P = square_points(side_m);
  Pose3 poses[2] = {{R1, translation_for(R1, P, m)}, {R2, translation_for(R2, P, m)}};
  double err[2];
  for (int k = 0; k < 2; ++k) {
    poses[k] = orthonormalized(poses[k]);
    err[k] = square_reprojection_error(camera, corners_px, side_m, poses[k]);
  }
  const int best = err[1] < err[0] ? 1 : 0;
  out->T_cam_marker = {poses[best], poses[1 - best]};
  out->reproj_err_px = {err[best], err[1 - best]};
  out->ambiguity = err[1 - best] > 0.0 ? err[best] / err[1 - best] : 1.0;
  if (!out->T_cam_marker[0].is_finite()) return {StatusCode::kInvalidArgument, "solve_square_pose: no finite pose"};
  return Status::ok();
}

Pose3 refine_square_pose(const CameraIntrinsics& camera, const std::array<Eigen::Vector2d, 4>& corners_px,
                         double side_m, const Pose3& T_in, int iterations) noexcept {
  const std::array<Eigen::Vector3d, 4> P = square_points(side_m);
  std::array<Eigen::Vector2d, 4> m;
  for (int i = 0; i < 4; ++i) m[i] = undistort_to_normalized(camera, corners_px[i]);
  return refine_pose_from_points(P.data(), m.data(), 4, T_in, iterations);
}

int choose_consistent_solution(const SquarePoseSolutions& s, const Pose3* previous,
                               double ambiguity_threshold) noexcept {
  if (previous == nullptr || s.ambiguity < ambiguity_threshold) return 0;
  const double a0 = rotation_angle_between(s.T_cam_marker[0].R, previous->R);
  const double a1 = rotation_angle_between(s.T_cam_marker[1].R, previous->R);
  return a1 < a0 ? 1 : 0;
}

const Pose3& PoseHistory::select(int id, const SquarePoseSolutions& solutions, double ambiguity_threshold) noexcept {
  Entry* entry = nullptr;
  for (Entry& e : entries_) {
    if (e.id == id) entry = &e;
  }
  const int k =
      choose_consistent_solution(solutions, entry != nullptr ? &entry->T_cam_marker : nullptr, ambiguity_threshold);
  if (entry == nullptr) {
    entry = entries_.emplace_back(Entry{id, solutions.T_cam_marker[static_cast<std::size_t>(k)]});
    if (entry == nullptr) return solutions.T_cam_marker[static_cast<std::size_t>(k)];  // full: no memory kept
  }
  entry->T_cam_marker = solutions.T_cam_marker[static_cast<std::size_t>(k)];
  return entry->T_cam_marker;
}

}  // namespace arkin::vision
