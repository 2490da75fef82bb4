#include "render/render_camera.hpp"

#include <algorithm>
#include <cmath>

#include "render/limits.hpp"

namespace arkin::render {

Expected<RenderCamera> make_render_camera(const CameraIntrinsics& intrinsics, double near_m, double far_m) {
  if (!(intrinsics.fx > 0) || !(intrinsics.fy > 0) || !std::isfinite(intrinsics.cx) || !std::isfinite(intrinsics.cy)) {
    return Status(StatusCode::kInvalidArgument, "camera: focal lengths must be positive and centre finite");
  }
  if (!arkin::limits::frame_fits(intrinsics.width, intrinsics.height, limits::kMaxFrameWidth,
                                 limits::kMaxFrameHeight)) {
    return Status(StatusCode::kInvalidArgument, "camera: image size outside the frame capacity");
  }
  if (!(near_m > 0) || !(far_m > near_m) || !std::isfinite(far_m)) {
    return Status(StatusCode::kInvalidArgument, "camera: need 0 < near < far (metres)");
  }
  for (double d : intrinsics.distortion) {
    if (!std::isfinite(d)) {
      return Status(StatusCode::kInvalidArgument, "camera: distortion coefficients must be finite");
    }
  }
  RenderCamera c;
  c.intrinsics = intrinsics;
  c.near_m = static_cast<float>(near_m);
  c.far_m = static_cast<float>(far_m);
  c.distorted = intrinsics.has_distortion();
  c.k1 = static_cast<float>(intrinsics.distortion[0]);
  c.k2 = static_cast<float>(intrinsics.distortion[1]);
  c.p1 = static_cast<float>(intrinsics.distortion[2]);
  c.p2 = static_cast<float>(intrinsics.distortion[3]);
  c.k3 = static_cast<float>(intrinsics.distortion[4]);
  const double w = intrinsics.width, h = intrinsics.height;
  if (!c.distorted) {
    // Guard band of half a frame on each side: far enough that clipped edges never show.
    c.clip_x_min = static_cast<float>((-0.5 * w - 0.5 - intrinsics.cx) / intrinsics.fx);
    c.clip_x_max = static_cast<float>((1.5 * w - 0.5 - intrinsics.cx) / intrinsics.fx);
    c.clip_y_min = static_cast<float>((-0.5 * h - 0.5 - intrinsics.cy) / intrinsics.fy);
    c.clip_y_max = static_cast<float>((1.5 * h - 0.5 - intrinsics.cy) / intrinsics.fy);
    return c;
  }
  // With distortion the polynomial is only trustworthy near the calibrated field: take the undistorted
  // image of the frame border and add a 10 % margin.
  double x_min = 1e9, x_max = -1e9, y_min = 1e9, y_max = -1e9;
  constexpr int kSamples = 32;
  for (int i = 0; i <= kSamples; ++i) {
    const double s = static_cast<double>(i) / kSamples;
    const Eigen::Vector2d border[4] = {
        {s * (w - 1), 0.0}, {s * (w - 1), h - 1}, {0.0, s * (h - 1)}, {w - 1, s * (h - 1)}};
    for (const Eigen::Vector2d& p : border) {
      const Eigen::Vector2d n = undistort_to_normalized(intrinsics, p, 20);
      x_min = std::min(x_min, n.x());
      x_max = std::max(x_max, n.x());
      y_min = std::min(y_min, n.y());
      y_max = std::max(y_max, n.y());
    }
  }
  if (!std::isfinite(x_min + x_max + y_min + y_max) || !(x_max > x_min) || !(y_max > y_min)) {
    return Status(StatusCode::kInvalidArgument, "camera: distortion model cannot be inverted over the frame");
  }
  const double mx = 0.1 * (x_max - x_min), my = 0.1 * (y_max - y_min);
  c.clip_x_min = static_cast<float>(x_min - mx);
  c.clip_x_max = static_cast<float>(x_max + mx);
  c.clip_y_min = static_cast<float>(y_min - my);
  c.clip_y_max = static_cast<float>(y_max + my);
  return c;
}

}  // namespace arkin::render
