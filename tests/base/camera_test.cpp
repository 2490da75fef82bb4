#include "base/camera.hpp"

#include <gtest/gtest.h>

namespace {

TEST(CameraIntrinsics, PinholeProjectionWithoutDistortion) {
  const arkin::CameraIntrinsics camera;
  const Eigen::Vector2d pixel = arkin::project(camera, Eigen::Vector3d(0.1, -0.05, 1.0));
  EXPECT_NEAR(pixel.x(), 319.5 + 60.0, 1e-12);
  EXPECT_NEAR(pixel.y(), 239.5 - 30.0, 1e-12);
  EXPECT_FALSE(camera.has_distortion());
}

TEST(CameraIntrinsics, UndistortInvertsDistort) {
  arkin::CameraIntrinsics camera;
  camera.distortion = {-0.28, 0.07, 0.001, -0.0005, 0.0};
  for (double x = -0.5; x <= 0.5; x += 0.1) {
    for (double y = -0.4; y <= 0.4; y += 0.1) {
      const Eigen::Vector2d pixel = arkin::project(camera, Eigen::Vector3d(x, y, 1.0));
      const Eigen::Vector2d back = arkin::undistort_to_normalized(camera, pixel, 20);
      EXPECT_NEAR(back.x(), x, 1e-6);
      EXPECT_NEAR(back.y(), y, 1e-6);
    }
  }
}

}  // namespace
