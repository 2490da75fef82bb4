// RenderCamera: the camera the renderer registers virtual geometry with.
//
// OpenCV convention (x right, y down, z forward, metres; pixel centres at integer coordinates), the
// intrinsics and k1 k2 p1 p2 k3 distortion of base/camera.hpp, plus near/far planes (metres). Distortion is
// applied to every projected vertex so the overlay lands where the raw (distorted) image shows the object;
// edges between vertices stay straight, so long edges near the border of a strongly distorted lens bend
// less than the real image does.
#pragma once

#include <Eigen/Core>

#include "base/camera.hpp"
#include "base/status.hpp"

namespace arkin::render {

struct RenderCamera {
  CameraIntrinsics intrinsics;
  float near_m = 0.01f;
  float far_m = 100.0f;
  // Clip window in undistorted normalised coordinates (x/z, y/z): the frame plus a guard band, so that
  // clipped edges never show and projected coordinates stay small enough for fixed point.
  float clip_x_min = -1, clip_x_max = 1, clip_y_min = -1, clip_y_max = 1;
  // Distortion coefficients as float, and whether any is non-zero.
  bool distorted = false;
  float k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
};

// Start-up: validates (positive focal lengths and size within the frame caps, 0 < near < far) and
// precomputes the clip window. Errors are static strings.
Expected<RenderCamera> make_render_camera(const CameraIntrinsics& intrinsics, double near_m, double far_m);

// A camera-space point (metres, z >= near) -> pixel, distortion included: the rasterizer's vertex
// projection, which must agree with cv::projectPoints.
inline Eigen::Vector2f project_vertex(const RenderCamera& c, float x, float y, float z) noexcept {
  const float inv = 1.0f / z;
  float u = x * inv, v = y * inv;
  if (c.distorted) {
    const float r2 = u * u + v * v;
    const float radial = 1.0f + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3));
    const float du = u * radial + 2.0f * c.p1 * u * v + c.p2 * (r2 + 2.0f * u * u);
    const float dv = v * radial + c.p1 * (r2 + 2.0f * v * v) + 2.0f * c.p2 * u * v;
    u = du;
    v = dv;
  }
  return {static_cast<float>(c.intrinsics.fx) * u + static_cast<float>(c.intrinsics.cx),
          static_cast<float>(c.intrinsics.fy) * v + static_cast<float>(c.intrinsics.cy)};
}

}  // namespace arkin::render
