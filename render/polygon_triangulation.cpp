#include "render/polygon_triangulation.hpp"

#include <cmath>

namespace arkin::render {
namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

bool inside_or_on(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                  const Eigen::Vector2d& c) {
  return cross2(a, b, p) >= 0 && cross2(b, c, p) >= 0 && cross2(c, a, p) >= 0;
}

void fan(const std::vector<int>& ring, std::vector<std::array<int, 3>>& out) {
  for (std::size_t i = 1; i + 1 < ring.size(); ++i) {
    out.push_back({ring[0], ring[i], ring[i + 1]});
  }
}

}  // namespace

void triangulate_polygon(std::span<const Eigen::Vector3f> corners, std::vector<std::array<int, 3>>& out) {
  const std::size_t n = corners.size();
  if (n < 3) {
    return;
  }
  std::vector<int> ring(n);
  for (std::size_t i = 0; i < n; ++i) {
    ring[i] = static_cast<int>(i);
  }
  if (n == 3 || n > kMaxEarClipVertices) {
    fan(ring, out);
    return;
  }
  // Newell's normal: robust for non-convex polygons; the dominant axis is dropped to get 2-D coordinates.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d a = corners[i].cast<double>();
    const Eigen::Vector3d b = corners[(i + 1) % n].cast<double>();
    normal += Eigen::Vector3d((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                              (a.x() - b.x()) * (a.y() + b.y()));
  }
  int axis = 0;
  normal.cwiseAbs().maxCoeff(&axis);
  if (!(std::abs(normal[axis]) > 0.0)) {
    fan(ring, out);  // zero area (or NaN): nothing to clip against
    return;
  }
  const int u = (axis + 1) % 3;
  const int v = (axis + 2) % 3;
  // Projected onto (u, v) the polygon is counter-clockwise exactly when normal[axis] > 0.
  const double flip = normal[axis] > 0 ? 1.0 : -1.0;
  std::vector<Eigen::Vector2d> p(n);
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = Eigen::Vector2d(corners[i][u], flip * corners[i][v]);
  }
  // Each pass removes one ear; a pass without an ear means a degenerate remainder, which is fanned.
  while (ring.size() > 3) {
    bool clipped = false;
    const std::size_t m = ring.size();
    for (std::size_t i = 0; i < m && !clipped; ++i) {
      const int ia = ring[(i + m - 1) % m], ib = ring[i], ic = ring[(i + 1) % m];
      if (cross2(p[ia], p[ib], p[ic]) <= 0) {
        continue;  // reflex or collinear corner
      }
      bool empty = true;
      for (std::size_t j = 0; j < m && empty; ++j) {
        const int k = ring[j];
        if (k == ia || k == ib || k == ic) {
          continue;
        }
        if (p[k] == p[ia] || p[k] == p[ib] || p[k] == p[ic]) {
          continue;  // a duplicated point on the ear's corner does not block it
        }
        empty = !inside_or_on(p[k], p[ia], p[ib], p[ic]);
      }
      if (empty) {
        out.push_back({ia, ib, ic});
        ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i));
        clipped = true;
      }
    }
    if (!clipped) {
      fan(ring, out);
      return;
    }
  }
  out.push_back({ring[0], ring[1], ring[2]});
}

}  // namespace arkin::render
