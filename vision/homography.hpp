// The projective map of the unit square onto a quadrilateral (Heckbert's closed form, no solve):
// (0,0) -> q[0], (1,0) -> q[1], (1,1) -> q[2], (0,1) -> q[3]. Pixels in, pixels out.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace arkin::vision {

struct SquareHomography {
  double a, b, c, d, e, f, g, h;
  [[nodiscard]] Eigen::Vector2d map(double u, double v) const noexcept {
    const double w = 1.0 / (g * u + h * v + 1.0);
    return {(a * u + b * v + c) * w, (d * u + e * v + f) * w};
  }
};

inline bool square_to_quad(const std::array<Eigen::Vector2d, 4>& q, SquareHomography* out) noexcept {
  const double x0 = q[0].x(), y0 = q[0].y(), x1 = q[1].x(), y1 = q[1].y();
  const double x2 = q[2].x(), y2 = q[2].y(), x3 = q[3].x(), y3 = q[3].y();
  const double sx = x0 - x1 + x2 - x3, sy = y0 - y1 + y2 - y3;
  double g = 0.0, h = 0.0;
  if (std::abs(sx) > 1e-12 || std::abs(sy) > 1e-12) {
    const double dx1 = x1 - x2, dx2 = x3 - x2, dy1 = y1 - y2, dy2 = y3 - y2;
    const double den = dx1 * dy2 - dx2 * dy1;
    if (std::abs(den) < 1e-12) return false;
    g = (sx * dy2 - dx2 * sy) / den;
    h = (dx1 * sy - sx * dy1) / den;
  }
  *out = {x1 - x0 + g * x1, x3 - x0 + h * x3, x0, y1 - y0 + g * y1, y3 - y0 + h * y3, y0, g, h};
  return true;
}

}  // namespace arkin::vision
