#include "render/primitives.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace arkin::render {
namespace {

std::uint32_t add_vertex(TriangleSoup& out, const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
  MeshVertex v;
  Eigen::Vector3f unit = n.norm() > 0 ? n.normalized() : Eigen::Vector3f(0, 1, 0);
  for (int a = 0; a < 3; ++a) {
    v.position[a] = p[a];
    v.normal[a] = unit[a];
  }
  out.vertices.push_back(v);
  return static_cast<std::uint32_t>(out.vertices.size() - 1);
}

Eigen::Vector3f position(const TriangleSoup& out, std::uint32_t i) {
  return Eigen::Vector3f(out.vertices[i].position[0], out.vertices[i].position[1], out.vertices[i].position[2]);
}

// Emits (a, b, c) wound counter-clockwise around `outward`.
void add_triangle(TriangleSoup& out, std::uint32_t a, std::uint32_t b, std::uint32_t c,
                  const Eigen::Vector3f& outward) {
  const Eigen::Vector3f e1 = position(out, b) - position(out, a), e2 = position(out, c) - position(out, a);
  const Eigen::Vector3f n = e1.cross(e2);
  if (n.squaredNorm() <= 1e-10f * e1.squaredNorm() * e2.squaredNorm()) {
    return;  // degenerate (at a pole of the sphere): its winding would be rounding noise
  }
  if (n.dot(outward) >= 0) {
    out.triangles.push_back({{a, b, c}});
  } else {
    out.triangles.push_back({{a, c, b}});
  }
}

// A flat disc (cap) at height y with the given outward normal direction (+Y or -Y).
void add_disc(TriangleSoup& out, float radius, float y, float normal_y, int segments) {
  const Eigen::Vector3f n(0, normal_y, 0);
  const std::uint32_t centre = add_vertex(out, Eigen::Vector3f(0, y, 0), n);
  const std::uint32_t first = static_cast<std::uint32_t>(out.vertices.size());
  for (int i = 0; i < segments; ++i) {
    const float t = 2.0f * std::numbers::pi_v<float> * static_cast<float>(i) / static_cast<float>(segments);
    add_vertex(out, Eigen::Vector3f(radius * std::sin(t), y, radius * std::cos(t)), n);
  }
  for (int i = 0; i < segments; ++i) {
    add_triangle(out, centre, first + static_cast<std::uint32_t>(i),
                 first + static_cast<std::uint32_t>((i + 1) % segments), n);
  }
}

}  // namespace

void tessellate_box(float sx, float sy, float sz, TriangleSoup& out) {
  const Eigen::Vector3f h(sx * 0.5f, sy * 0.5f, sz * 0.5f);
  for (int axis = 0; axis < 3; ++axis) {
    for (float sign : {-1.0f, 1.0f}) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = sign;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      std::uint32_t corner[4];
      const float du[4] = {-1, 1, 1, -1}, dv[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector3f p;
        p[axis] = sign * h[axis];
        p[u] = du[k] * h[u];
        p[v] = dv[k] * h[v];
        corner[k] = add_vertex(out, p, n);
      }
      add_triangle(out, corner[0], corner[1], corner[2], n);
      add_triangle(out, corner[0], corner[2], corner[3], n);
    }
  }
}

void tessellate_cylinder(float radius, float height, bool bottom, bool side, bool top, int segments,
                         TriangleSoup& out) {
  const float y0 = -height * 0.5f, y1 = height * 0.5f;
  if (side) {
    const std::uint32_t first = static_cast<std::uint32_t>(out.vertices.size());
    for (int i = 0; i < segments; ++i) {
      const float t = 2.0f * std::numbers::pi_v<float> * static_cast<float>(i) / static_cast<float>(segments);
      const Eigen::Vector3f n(std::sin(t), 0, std::cos(t));
      add_vertex(out, Eigen::Vector3f(radius * n.x(), y0, radius * n.z()), n);
      add_vertex(out, Eigen::Vector3f(radius * n.x(), y1, radius * n.z()), n);
    }
    for (int i = 0; i < segments; ++i) {
      const std::uint32_t a = first + 2 * static_cast<std::uint32_t>(i);
      const std::uint32_t b = first + 2 * static_cast<std::uint32_t>((i + 1) % segments);
      const float t = 2.0f * std::numbers::pi_v<float> * (static_cast<float>(i) + 0.5f) / static_cast<float>(segments);
      const Eigen::Vector3f outward(std::sin(t), 0, std::cos(t));
      add_triangle(out, a, b, b + 1, outward);
      add_triangle(out, a, b + 1, a + 1, outward);
    }
  }
  if (bottom) {
    add_disc(out, radius, y0, -1.0f, segments);
  }
  if (top) {
    add_disc(out, radius, y1, 1.0f, segments);
  }
}

void tessellate_cone(float bottom_radius, float height, bool bottom, bool side, int segments, TriangleSoup& out) {
  const float y0 = -height * 0.5f, y1 = height * 0.5f;
  if (side) {
    // One apex vertex per segment so each slice gets its own smooth normal.
    const float slope = height > 0 ? bottom_radius / height : 0.0f;
    for (int i = 0; i < segments; ++i) {
      const float pi2 = 2.0f * std::numbers::pi_v<float>;
      const float ta = pi2 * static_cast<float>(i) / static_cast<float>(segments);
      const float tb = pi2 * static_cast<float>(i + 1) / static_cast<float>(segments);
      const float tm = pi2 * (static_cast<float>(i) + 0.5f) / static_cast<float>(segments);
      auto normal_at = [slope](float t) { return Eigen::Vector3f(std::sin(t), slope, std::cos(t)); };
      const std::uint32_t a = add_vertex(
          out, Eigen::Vector3f(bottom_radius * std::sin(ta), y0, bottom_radius * std::cos(ta)), normal_at(ta));
      const std::uint32_t b = add_vertex(
          out, Eigen::Vector3f(bottom_radius * std::sin(tb), y0, bottom_radius * std::cos(tb)), normal_at(tb));
      const std::uint32_t apex = add_vertex(out, Eigen::Vector3f(0, y1, 0), normal_at(tm));
      add_triangle(out, a, b, apex, normal_at(tm));
    }
  }
  if (bottom) {
    add_disc(out, bottom_radius, y0, -1.0f, segments);
  }
}

void tessellate_sphere(float radius, int segments, int stacks, TriangleSoup& out) {
  const std::uint32_t first = static_cast<std::uint32_t>(out.vertices.size());
  const std::uint32_t columns = static_cast<std::uint32_t>(segments) + 1;
  for (int s = 0; s <= stacks; ++s) {
    const float phi = std::numbers::pi_v<float> * static_cast<float>(s) / static_cast<float>(stacks);
    for (int i = 0; i <= segments; ++i) {
      const float t = 2.0f * std::numbers::pi_v<float> * static_cast<float>(i) / static_cast<float>(segments);
      const Eigen::Vector3f n(std::sin(phi) * std::sin(t), std::cos(phi), std::sin(phi) * std::cos(t));
      add_vertex(out, radius * n, n);
    }
  }
  for (int s = 0; s < stacks; ++s) {
    for (int i = 0; i < segments; ++i) {
      const std::uint32_t a = first + static_cast<std::uint32_t>(s) * columns + static_cast<std::uint32_t>(i);
      const std::uint32_t b = a + 1, c = a + columns, d = c + 1;
      const Eigen::Vector3f centre = (position(out, a) + position(out, d)) * 0.5f;
      add_triangle(out, a, c, d, centre);
      add_triangle(out, a, d, b, centre);
    }
  }
}

}  // namespace arkin::render
