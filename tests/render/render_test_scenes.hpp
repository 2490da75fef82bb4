// Small scenes shared by the renderer tests: a camera, frames, and meshes built in code.
#pragma once

#include <vector>

#include "base/image_view.hpp"
#include "render/mesh_set.hpp"
#include "render/render_camera.hpp"

namespace arkin::render::test {

inline RenderCamera vga_camera(double near_m = 0.05, double far_m = 50.0) {
  CameraIntrinsics c;  // 640x480, f 600, centre 319.5 239.5
  return make_render_camera(c, near_m, far_m).value();
}

struct Frame {
  std::vector<Rgb8> pixels;
  int width = 0, height = 0;
  Frame(int w, int h, Rgb8 fill = {0, 0, 0}) : pixels(static_cast<std::size_t>(w) * h, fill), width(w), height(h) {}
  ImageView<Rgb8> view() { return {pixels.data(), width, height}; }
  Rgb8& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

// A rectangle in its own plane: corners p00, p10, p11, p01 counter-clockwise seen from the front, split into
// nx * ny quads whose interior grid points are jittered by `jitter` (fraction of a cell) so that edges
// land at arbitrary sub-pixel positions.
inline void add_grid(MeshSetBuilder& builder, const Eigen::Vector3f& p00, const Eigen::Vector3f& p10,
                     const Eigen::Vector3f& p01, int nx, int ny, float jitter, const float color[3],
                     const float emissive[3], bool solid, std::uint16_t body = 0, float transparency = 0.0f) {
  std::vector<MeshVertex> vertices;
  std::vector<MeshTriangle> triangles;
  const Eigen::Vector3f u = p10 - p00, v = p01 - p00;
  const Eigen::Vector3f n = u.cross(v).normalized();
  unsigned state = 12345u;
  auto random = [&state]() {
    state = state * 1103515245u + 12345u;
    return static_cast<float>((state >> 8) & 0xFFFF) / 65535.0f - 0.5f;
  };
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      float a = static_cast<float>(i) / nx, b = static_cast<float>(j) / ny;
      if (i > 0 && i < nx && j > 0 && j < ny) {
        a += jitter * random() / nx;
        b += jitter * random() / ny;
      }
      MeshVertex mv;
      const Eigen::Vector3f p = p00 + a * u + b * v;
      for (int k = 0; k < 3; ++k) {
        mv.position[k] = p[k];
        mv.normal[k] = n[k];
        mv.color[k] = color[k];
      }
      vertices.push_back(mv);
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const std::uint32_t a = static_cast<std::uint32_t>(j * (nx + 1) + i), b = a + 1,
                          c = a + static_cast<std::uint32_t>(nx + 1), d = c + 1;
      triangles.push_back({{a, b, d}});
      triangles.push_back({{a, d, c}});
    }
  }
  Mesh mesh;
  mesh.body = body;
  mesh.solid = solid;
  mesh.transparency = transparency;
  for (int k = 0; k < 3; ++k) {
    mesh.emissive[k] = emissive[k];
  }
  builder.add_mesh(mesh, vertices, triangles);
}

}  // namespace arkin::render::test
