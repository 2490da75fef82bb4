// IPPE square pose: exactness on perfect corners, both solutions, distortion, refinement, temporal
// disambiguation, the 50 mm @ 0.5 m target through the whole detector, and no heap.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "base/heap_guard.hpp"
#include "vision/detector.hpp"
#include "vision/pose_ippe.hpp"
#include "vision/synthetic.hpp"

namespace arkin::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

std::array<Eigen::Vector2d, 4> project_square(const CameraIntrinsics& cam, const Pose3& T, double side) {
  const double h = 0.5 * side;
  const Eigen::Vector3d P[4] = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  std::array<Eigen::Vector2d, 4> out;
  for (int i = 0; i < 4; ++i) out[i] = project(cam, T * P[i]);
  return out;
}

TEST(VisionPose, ExactCornersGiveTheExactPoseAsBestSolution) {
  CameraIntrinsics cam;
  for (int i = 0; i < 50; ++i) {
    const Pose3 T = marker_pose_for_pixel(cam, 100.0 + 9.0 * i, 80.0 + 6.0 * i, 40.0 + 3.0 * i, 0.05, 0.37 * i,
                                          (5 + i % 9 * 6) * kDeg, 0.9 * i);
    SquarePoseSolutions s;
    ASSERT_TRUE(solve_square_pose(cam, project_square(cam, T, 0.05), 0.05, &s).is_ok());
    EXPECT_LT(rotation_angle_between(s.best().R, T.R), 1e-7) << i;
    EXPECT_LT(translation_distance(s.best(), T), 1e-9) << i;
    EXPECT_LT(s.reproj_err_px[0], 1e-6);
    EXPECT_GE(s.reproj_err_px[1], s.reproj_err_px[0]);
    EXPECT_GE(s.ambiguity, 0.0);
    EXPECT_LE(s.ambiguity, 1.0);
    // The other solution is the mirror flip: a genuinely different rotation.
    EXPECT_GT(rotation_angle_between(s.T_cam_marker[1].R, T.R), 1e-3);
  }
}

TEST(VisionPose, DistortedCornersAreUndistortedFirst) {
  CameraIntrinsics cam;
  cam.distortion = {-0.2, 0.05, 0.001, -0.002, 0.01};
  const Pose3 T = marker_pose_for_pixel(cam, 520.0, 90.0, 70.0, 0.08, 0.4, 30 * kDeg, 0.3);
  SquarePoseSolutions s;
  ASSERT_TRUE(solve_square_pose(cam, project_square(cam, T, 0.08), 0.08, &s).is_ok());
  EXPECT_LT(rotation_angle_between(s.best().R, T.R), 1e-5);
  EXPECT_LT(translation_distance(s.best(), T), 1e-6);
}

TEST(VisionPose, RefinementNeverIncreasesTheError) {
  CameraIntrinsics cam;
  std::uint32_t lcg = 7;
  auto noise = [&] {
    lcg = lcg * 1664525U + 1013904223U;
    return ((lcg >> 8) / 16777216.0 - 0.5) * 0.6;  // +-0.3 px
  };
  int improved = 0;
  for (int i = 0; i < 30; ++i) {
    const Pose3 T = marker_pose_for_pixel(cam, 320.0, 240.0, 60.0, 0.05, 0.2 * i, 35 * kDeg, 0.5 * i);
    std::array<Eigen::Vector2d, 4> c = project_square(cam, T, 0.05);
    for (auto& p : c) p += Eigen::Vector2d(noise(), noise());
    SquarePoseSolutions s;
    ASSERT_TRUE(solve_square_pose(cam, c, 0.05, &s).is_ok());
    heap_guard::Scope guard;
    const Pose3 refined = refine_square_pose(cam, c, 0.05, s.best());
    EXPECT_EQ(guard.allocations(), 0U);
    const double before = square_reprojection_error(cam, c, 0.05, s.best());
    const double after = square_reprojection_error(cam, c, 0.05, refined);
    EXPECT_LE(after, before + 1e-9);
    improved += after < before - 1e-6 ? 1 : 0;
  }
  EXPECT_GT(improved, 10);  // IPPE is not the least-squares optimum on noisy corners; refinement helps
}

TEST(VisionPose, DegenerateInputIsAnError) {
  CameraIntrinsics cam;
  SquarePoseSolutions s;
  std::array<Eigen::Vector2d, 4> same{Eigen::Vector2d(10, 10), Eigen::Vector2d(10, 10), Eigen::Vector2d(10, 10),
                                      Eigen::Vector2d(10, 10)};
  EXPECT_FALSE(solve_square_pose(cam, same, 0.05, &s).is_ok());
  std::array<Eigen::Vector2d, 4> ok = project_square(cam, Pose3::translation({0, 0, 1}), 0.05);
  EXPECT_EQ(solve_square_pose(cam, ok, -1.0, &s).code(), StatusCode::kInvalidArgument);
  ok[2].x() = std::nan("");
  EXPECT_EQ(solve_square_pose(cam, ok, 0.05, &s).code(), StatusCode::kInvalidArgument);
}

// A slow, nearly fronto-parallel sequence of a small marker (50 px, tilt 6-8 deg, +-0.2 px corner noise): the two
// IPPE flips explain the corners about equally well, so the frame-by-frame lowest-error solution sometimes picks
// the mirrored branch; the history keeps the branch consistent with the previous frame.
// (Measured: under stronger noise or tilt < 5 deg the history still errs on some frames; see docs/VISION.md.)
TEST(VisionPose, TemporalDisambiguationNeverFlipsOnASlowFrontoParallelSequence) {
  CameraIntrinsics cam;
  std::uint32_t lcg = 3;
  auto noise = [&] {
    lcg = lcg * 1664525U + 1013904223U;
    return ((lcg >> 8) / 16777216.0 - 0.5) * 0.4;
  };
  PoseHistory history;
  int raw_wrong = 0, tracked_wrong = 0;
  for (int frame = 0; frame < 200; ++frame) {
    const double tilt = (7.0 + std::sin(frame * 0.03)) * kDeg;
    const Pose3 T = marker_pose_for_pixel(cam, 330.0, 250.0, 50.0, 0.05, 0.1, tilt, 0.7);
    std::array<Eigen::Vector2d, 4> c = project_square(cam, T, 0.05);
    for (auto& p : c) p += Eigen::Vector2d(noise(), noise());
    SquarePoseSolutions s;
    ASSERT_TRUE(solve_square_pose(cam, c, 0.05, &s).is_ok());
    const double a0 = rotation_angle_between(s.T_cam_marker[0].R, T.R);
    const double a1 = rotation_angle_between(s.T_cam_marker[1].R, T.R);
    if (frame == 0) {
      // The track starts on the true branch (in use, the first frames are resolved by a confident view).
      SquarePoseSolutions seeded = s;
      if (a1 < a0) seeded.T_cam_marker[0] = s.T_cam_marker[1];
      seeded.ambiguity = 0.0;
      (void)history.select(7, seeded);
      continue;
    }
    heap_guard::Scope guard;
    const Pose3 tracked = history.select(7, s);
    EXPECT_EQ(guard.allocations(), 0U);
    raw_wrong += a0 > a1 ? 1 : 0;
    tracked_wrong += rotation_angle_between(tracked.R, T.R) > std::min(a0, a1) + 1e-12 ? 1 : 0;
  }
  EXPECT_GE(raw_wrong, 2);  // the problem is real in this sequence
  EXPECT_EQ(tracked_wrong, 0);
}

TEST(VisionPose, FiftyMillimetreTagAtHalfAMetreThroughTheDetector) {
  const MarkerFamily& f = *find_family("tag36h11");
  auto detector = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(f, DetectorParams{}, detector.get()).is_ok());
  auto ws = std::make_unique<DetectorWorkspace>();
  auto synth = std::make_unique<SyntheticWorkspace>();
  std::vector<Gray8> pixels(640 * 480);
  ImageView<Gray8> frame(pixels.data(), 640, 480);
  std::vector<double> rot, trans;
  for (int i = 0; i < 30; ++i) {
    SyntheticScene scene;
    scene.family = &f;
    scene.blur_sigma_px = 0.7;
    scene.noise_sigma = 2.0;
    scene.seed = 100 + i;
    SyntheticMarker m;
    m.id = 17 * i;
    m.T_cam_marker = marker_pose_for_pixel(scene.camera, 220.0 + 7.0 * i, 160.0 + 5.0 * i, 60.0, 0.05, 0.5 * i,
                                           (10 + i) * kDeg, 0.8 * i);
    ASSERT_NEAR(m.T_cam_marker.t.z(), 0.5, 1e-9);
    ASSERT_TRUE(scene.markers.push_back(m));
    ASSERT_TRUE(render_synthetic(scene, *synth, frame, nullptr).is_ok());
    heap_guard::Scope guard;
    const Detections& d = detect(*detector, *ws, frame);
    ASSERT_EQ(d.markers.size(), 1U) << i;
    SquarePoseSolutions s;
    ASSERT_TRUE(solve_square_pose(scene.camera, d.markers[0].corners, 0.05, &s).is_ok());
    const Pose3 refined = refine_square_pose(scene.camera, d.markers[0].corners, 0.05, s.best());
    EXPECT_EQ(guard.allocations(), 0U);
    rot.push_back(rotation_angle_between(refined.R, m.T_cam_marker.R) / kDeg);
    trans.push_back(translation_distance(refined, m.T_cam_marker) * 1000.0);
  }
  std::sort(rot.begin(), rot.end());
  std::sort(trans.begin(), trans.end());
  EXPECT_LT(rot[rot.size() / 2], 0.5);      // target: median rotation error <= 0.5 deg
  EXPECT_LT(trans[trans.size() / 2], 2.0);  // and translation <= 2 mm
}

}  // namespace
}  // namespace arkin::vision
