#include "kinematics/shape_distance.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace arkin::kinematics {

double point_box_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& half_extents) noexcept {
  const Eigen::Vector3d outside = (p.cwiseAbs() - half_extents).cwiseMax(0.0);
  return outside.norm();
}

double segment_box_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& half_extents) noexcept {
  const Eigen::Vector3d d = b - a;
  // The squared distance of p(t) = a + t d to the box is a sum over axes of (p_i - h_i)^2 above the slab,
  // (p_i + h_i)^2 below it, 0 inside: a quadratic between the parameters where p(t) crosses a face plane.
  double breaks[8];
  int n = 0;
  breaks[n++] = 0.0;
  breaks[n++] = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) continue;
    for (const double face : {half_extents[i], -half_extents[i]}) {
      const double t = (face - a[i]) / d[i];
      if (t > 0.0 && t < 1.0) breaks[n++] = t;
    }
  }
  for (int i = 1; i < n; ++i) {  // insertion sort of at most 8 values
    for (int j = i; j > 0 && breaks[j - 1] > breaks[j]; --j) std::swap(breaks[j - 1], breaks[j]);
  }
  double best = std::min(point_box_distance(a, half_extents), point_box_distance(b, half_extents));
  for (int k = 0; k + 1 < n; ++k) {
    const double t0 = breaks[k], t1 = breaks[k + 1];
    if (!(t1 > t0)) continue;
    const double tm = 0.5 * (t0 + t1);
    double A = 0.0, B = 0.0;  // the piece's quadratic A t^2 + B t + C (C does not move the minimum)
    for (int i = 0; i < 3; ++i) {
      const double p = a[i] + tm * d[i];
      if (p > half_extents[i] || p < -half_extents[i]) {  // outside the slab: (a_i -+ h_i + t d_i)^2
        const double c = p > half_extents[i] ? a[i] - half_extents[i] : a[i] + half_extents[i];
        A += d[i] * d[i];
        B += 2.0 * c * d[i];
      }
    }
    const double t = A > 0.0 ? std::clamp(-B / (2.0 * A), t0, t1) : (B > 0.0 ? t0 : t1);
    // Evaluate at the point itself rather than through the quadratic: no cancellation near contact.
    best = std::min(best, point_box_distance(a + t * d, half_extents));
  }
  return best;
}

namespace {

// Squared distance to the solid cylinder: one square root (the radial distance), none for the result.
inline double point_cylinder_distance_squared(const Eigen::Vector3d& p, double radius, double half_height) noexcept {
  const double radial = std::max(std::sqrt(p.x() * p.x() + p.y() * p.y()) - radius, 0.0);
  const double axial = std::max(std::abs(p.z()) - half_height, 0.0);
  return radial * radial + axial * axial;
}

}  // namespace

double point_cylinder_distance(const Eigen::Vector3d& p, double radius, double half_height) noexcept {
  return std::sqrt(point_cylinder_distance_squared(p, radius, half_height));
}

double segment_cylinder_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                                 double half_height) noexcept {
  // Distance to a convex solid is a convex function of the point, hence of t along the segment (and so is
  // its square, the distance being >= 0): golden-section search keeps a bracket [lo, hi] of a minimiser,
  // plateaus at 0 included. The distance is |b - a|-Lipschitz in t, so the true minimum is at least the
  // best value found minus |b - a| (hi - lo): that is what is returned, never above the true distance.
  const Eigen::Vector3d d = b - a;
  const auto f = [&](double t) { return point_cylinder_distance_squared(a + t * d, radius, half_height); };
  double lo = 0.0, hi = 1.0;
  double x1 = hi - kCylinderIterationShrink * (hi - lo), x2 = lo + kCylinderIterationShrink * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  double best = std::min({f(0.0), f(1.0), f1, f2});
  for (int it = 0; it < kCylinderIterations && best > 0.0; ++it) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kCylinderIterationShrink * (hi - lo);
      f1 = f(x1);
      best = std::min(best, f1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kCylinderIterationShrink * (hi - lo);
      f2 = f(x2);
      best = std::min(best, f2);
    }
  }
  return std::max(std::sqrt(best) - d.norm() * (hi - lo), 0.0);
}

double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept {
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

}  // namespace arkin::kinematics
