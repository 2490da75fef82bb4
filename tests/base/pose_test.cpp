#include "base/pose.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace {

TEST(Pose3, ComposeInvertTransform) {
  using arkin::Pose3;
  const Pose3 T_cam_marker =
      Pose3::from_axis_angle(Eigen::Vector3d(0, 0, 1), std::numbers::pi / 2, Eigen::Vector3d(0.1, 0.2, 0.5));
  const Pose3 T_marker_base = Pose3::translation(Eigen::Vector3d(0.05, 0, 0));
  const Pose3 T_cam_base = T_cam_marker * T_marker_base;
  // The base origin: 5 cm along marker x, which the camera sees along its y.
  EXPECT_TRUE(T_cam_base.t.isApprox(Eigen::Vector3d(0.1, 0.25, 0.5), 1e-12));
  const Pose3 round_trip = T_cam_base.inverse() * T_cam_base;
  EXPECT_LT(round_trip.t.norm(), 1e-12);
  EXPECT_LT(arkin::rotation_angle_between(round_trip.R, Eigen::Matrix3d::Identity()), 1e-9);
  const Eigen::Vector3d p_marker(1, 2, 3);
  EXPECT_TRUE((T_cam_marker.inverse() * (T_cam_marker * p_marker)).isApprox(p_marker, 1e-12));
  const Eigen::Vector3d corner = T_cam_marker.matrix().topRightCorner<3, 1>();
  EXPECT_TRUE(corner.isApprox(T_cam_marker.t));
}

TEST(Pose3, QuaternionRoundTripAndDistances) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()));
  const arkin::Pose3 a = arkin::Pose3::from_quaternion(Eigen::Vector3d(1, 0, 0), q);
  EXPECT_NEAR(a.quaternion().angularDistance(q), 0.0, 1e-12);
  const arkin::Pose3 b = arkin::Pose3::identity();
  EXPECT_NEAR(arkin::rotation_angle_between(a.R, b.R), 0.3, 1e-12);
  EXPECT_NEAR(arkin::translation_distance(a, b), 1.0, 1e-12);
  EXPECT_TRUE(a.is_finite());
  arkin::Pose3 bad = a;
  bad.t.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(bad.is_finite());
}

}  // namespace
