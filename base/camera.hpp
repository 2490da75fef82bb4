// CameraIntrinsics: a pinhole camera with OpenCV's distortion model, in OpenCV's convention:
// x right, y down, z forward (metres); pixel centres at integer coordinates.
// Shared by vision (undistorting detected corners) and render (distorting projected vertices) so the
// overlay and the detections agree with each other and with cv::projectPoints.
#pragma once

#include <Eigen/Core>
#include <array>

namespace arkin {

struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 600.0;
  double fy = 600.0;
  double cx = 319.5;
  double cy = 239.5;
  // k1, k2, p1, p2, k3 (cv::calibrateCamera's 5-coefficient model). All zero: no distortion.
  std::array<double, 5> distortion{0.0, 0.0, 0.0, 0.0, 0.0};

  [[nodiscard]] bool has_distortion() const noexcept {
    for (double d : distortion) {
      if (d != 0.0) {
        return true;
      }
    }
    return false;
  }
};

// Normalised image coordinates (x/z, y/z) -> distorted normalised coordinates.
inline Eigen::Vector2d distort_normalized(const CameraIntrinsics& c, const Eigen::Vector2d& xy) noexcept {
  const double k1 = c.distortion[0], k2 = c.distortion[1], p1 = c.distortion[2], p2 = c.distortion[3],
               k3 = c.distortion[4];
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

// A point in camera coordinates (z > 0) -> pixel, with distortion (what cv::projectPoints computes).
inline Eigen::Vector2d project(const CameraIntrinsics& c, const Eigen::Vector3d& p_cam) noexcept {
  const Eigen::Vector2d d = distort_normalized(c, Eigen::Vector2d(p_cam.x() / p_cam.z(), p_cam.y() / p_cam.z()));
  return {c.fx * d.x() + c.cx, c.fy * d.y() + c.cy};
}

// Pixel -> undistorted normalised coordinates, by fixed-point iteration (as cv::undistortPoints does);
// a fixed iteration count keeps the cost bounded. Exact when there is no distortion.
inline Eigen::Vector2d undistort_to_normalized(const CameraIntrinsics& c, const Eigen::Vector2d& pixel,
                                               int iterations = 10) noexcept {
  const Eigen::Vector2d distorted((pixel.x() - c.cx) / c.fx, (pixel.y() - c.cy) / c.fy);
  if (!c.has_distortion()) {
    return distorted;
  }
  const double k1 = c.distortion[0], k2 = c.distortion[1], p1 = c.distortion[2], p2 = c.distortion[3],
               k3 = c.distortion[4];
  double x = distorted.x(), y = distorted.y();
  for (int i = 0; i < iterations; ++i) {
    const double r2 = x * x + y * y;
    const double inverse_radial = 1.0 / (1.0 + r2 * (k1 + r2 * (k2 + r2 * k3)));
    const double dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    const double dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    x = (distorted.x() - dx) * inverse_radial;
    y = (distorted.y() - dy) * inverse_radial;
  }
  return {x, y};
}

}  // namespace arkin
