// The tracked pen: pivot calibration (documented pose noise, outliers, refusals), stillness and the three-point
// pick, Gram-Schmidt frames and their refusals, end to end through the synthetic camera against pen_script's ground
// truth. (The [pen] scene table and the scene write-back: pen_scene_test.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "base/heap_guard.hpp"
#include "firmware_like/pen/frame_picking.hpp"
#include "firmware_like/pen/pen_camera.hpp"
#include "firmware_like/pen/pen_script.hpp"
#include "firmware_like/pen/pivot_calibration.hpp"

namespace arkin::pen {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Deterministic Gaussian noise on every platform (own LCG + Box-Muller).
class Noise {
 public:
  explicit Noise(std::uint64_t seed) : state_(seed) {}
  double uniform() {
    state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(state_ >> 11) + 0.5) / 9007199254740992.0;
  }
  double gauss() { return std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * kPi * uniform()); }
  Eigen::Vector3d gauss3(double sigma) { return sigma * Eigen::Vector3d(gauss(), gauss(), gauss()); }

 private:
  std::uint64_t state_;
};

// The documented pose noise of one marker pose (docs/REGISTRATION.md): 0.3 mm per axis, 0.2 degrees per axis.
Pose3 noisy(const Pose3& T, Noise& noise, double sigma_t = 0.0003, double sigma_r = 0.2 * kDeg) {
  const Eigen::Vector3d w = noise.gauss3(sigma_r);
  return {Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * T.R, T.t + noise.gauss3(sigma_t)};
}

TEST(PenPivot, RecoversTheTipWithin1mmUnderTheDocumentedNoise) {
  const PenWorld world = pen_world();
  Noise noise(11);
  PivotCalibration calibration;
  for (int i = 0; i < 300; ++i) {
    const Pose3 T_cam_pen = world.T_cam_world * pivot_script(world, i * kPivotSeconds / 300.0);
    heap_guard::Scope guard;
    ASSERT_TRUE(calibration.add(noisy(T_cam_pen, noise)));
    ASSERT_EQ(guard.allocations(), 0U);
  }
  const PivotResult r = calibration.solve();
  ASSERT_TRUE(r.ok()) << r.status.message();
  EXPECT_LT((r.tip_pen - world.tip_pen).norm(), 1e-3);
  EXPECT_LT((r.pivot_ref - world.T_cam_world * world.pivot_world).norm(), 1e-3);
  EXPECT_GT(r.rms_m, 1e-4);  // the noise is there and is reported
  EXPECT_LT(r.rms_m, 1.5e-3);
  EXPECT_EQ(r.poses_used, 300);
  EXPECT_LT(r.condition, 2000.0);
}

TEST(PenPivot, FlippedPosesAreRejectedAsOutliers) {
  const PenWorld world = pen_world();
  Noise noise(5);
  PivotCalibration calibration;
  for (int i = 0; i < 200; ++i) {
    Pose3 T = noisy(world.T_cam_world * pivot_script(world, i * 0.05), noise);
    if (i % 20 == 7) T.R = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitX()).toRotationMatrix() * T.R;  // a flip
    ASSERT_TRUE(calibration.add(T));
  }
  const PivotResult r = calibration.solve();
  ASSERT_TRUE(r.ok()) << r.status.message();
  EXPECT_EQ(r.poses_rejected, 10);
  EXPECT_LT((r.tip_pen - world.tip_pen).norm(), 1e-3);
}

TEST(PenPivot, RefusesTooFewPosesTooLittleRotationAndLargeResiduals) {
  const PenWorld world = pen_world();
  Noise noise(3);
  PivotCalibration few;
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(few.add(world.T_cam_world * pivot_script(world, i * 0.1)));
  EXPECT_EQ(few.solve().status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(few.solve().status.message()).find("too few"), std::string::npos);

  PivotCalibration still;  // the pen held without pivoting: one orientation, noisy
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(still.add(noisy(world.T_cam_world * pivot_script(world, 0.0), noise)));
  const PivotResult s = still.solve();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(std::string(s.status.message()).find("did not rotate enough"), std::string::npos);

  PivotCalibration slipping;  // the tip wanders 1 cm while pivoting
  for (int i = 0; i < 200; ++i) {
    Pose3 T = world.T_cam_world * pivot_script(world, i * 0.05);
    T.t += Eigen::Vector3d(0.005 * std::sin(0.1 * i), 0.005 * std::cos(0.13 * i), 0.0);
    ASSERT_TRUE(slipping.add(T));
  }
  const PivotResult sl = slipping.solve();
  EXPECT_FALSE(sl.ok());
  EXPECT_GT(sl.rms_m, 1.5e-3);
  EXPECT_NE(std::string(sl.status.message()).find("residual is too large"), std::string::npos);

  PivotCalibration calibration;
  Pose3 bad;
  bad.t.x() = std::nan("");
  EXPECT_FALSE(calibration.add(bad));
  EXPECT_EQ(calibration.size(), 0U);
}

TEST(PenPivot, ThroughTheSyntheticCameraRecoversTheTipWithin1mm) {
  const PenWorld world = pen_world();
  const CameraIntrinsics camera;
  const PenMarkers markers;
  SyntheticPenCamera synthetic(camera, *vision::find_family("tag36h11"), markers);
  PenTracker tracker(camera, markers);
  PivotCalibration calibration;
  int seen = 0;
  const int frames = 120;  // 10 fps over the 12 s script: enough poses, and quick under the sanitizers
  for (int k = 0; k < frames; ++k) {
    const Pose3 T_cam_pen = world.T_cam_world * pivot_script(world, k * kPivotSeconds / frames);
    const PenObservation o =
        tracker.observe(synthetic.capture(world.T_cam_world, T_cam_pen, static_cast<std::uint64_t>(k + 1)));
    if (o.pen_seen) {
      ++seen;
      ASSERT_TRUE(calibration.add(o.T_cam_pen));
    }
  }
  EXPECT_GT(seen, frames * 9 / 10);
  const PivotResult r = calibration.solve();
  ASSERT_TRUE(r.ok()) << r.status.message() << " rms " << r.rms_m;
  EXPECT_LT((r.tip_pen - world.tip_pen).norm(), 1e-3) << r.tip_pen.transpose();
}

TEST(PenStillness, ARestGivesOnePointAveragedWithoutOutliers) {
  StillnessParams params;
  StillPoint still(params);
  Noise noise(9);
  const Eigen::Vector3d p(0.1, 0.2, 0.03);
  int ready = 0, rejected = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  heap_guard::Scope guard;
  for (int k = 0; k < 200; ++k) {
    Eigen::Vector3d s = p + noise.gauss3(0.0003);
    if (k % 17 == 5) s += Eigen::Vector3d(0.02, 0.0, 0.0);  // a wrong pose now and then
    if (still.push(&s) == StillState::kPointReady) {
      ++ready;
      point = still.point();
      rejected = still.rejected();
    }
  }
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_EQ(ready, 1);  // one rest, one point, however long
  EXPECT_GT(rejected, 0);
  EXPECT_LT((point - p).norm(), 3e-4);
  // Motion re-arms it; the next rest gives the next point.
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector3d s = p + Eigen::Vector3d(0.002 * k, 0.0, 0.0);
    EXPECT_NE(still.push(&s), StillState::kPointReady);
  }
  EXPECT_FALSE(still.needs_motion());
  const Eigen::Vector3d q = p + Eigen::Vector3d(0.08, 0.0, 0.0);
  int second = 0;
  for (int k = 0; k < 60; ++k) {
    const Eigen::Vector3d s = q + noise.gauss3(0.0003);
    second += still.push(&s) == StillState::kPointReady ? 1 : 0;
  }
  EXPECT_EQ(second, 1);
  EXPECT_LT((still.point() - q).norm(), 3e-4);
}

TEST(PenStillness, MotionAndLostFramesGiveNoPoint) {
  StillPoint still;
  for (int k = 0; k < 300; ++k) {  // a slow drift, 0.5 mm per frame, is not still
    const Eigen::Vector3d s(0.0005 * k, 0.0, 0.0);
    EXPECT_NE(still.push(&s), StillState::kPointReady);
  }
  StillPoint flicker;
  const Eigen::Vector3d p(0.0, 0.0, 0.0);
  for (int k = 0; k < 300; ++k) {  // the pen lost every 20th frame: never 30 still frames in a row after a window
    EXPECT_NE(flicker.push(k % 20 == 19 ? nullptr : &p), StillState::kPointReady);
  }
}

TEST(PenFrame, GramSchmidtGivesARightHandedOrthonormalFrame) {
  const Pose3 truth = Pose3::from_axis_angle(Eigen::Vector3d(0.2, -0.3, 1.0), 0.7, Eigen::Vector3d(0.1, 0.2, 0.3));
  const Eigen::Vector3d o = truth.t, px = truth * Eigen::Vector3d(0.1, 0, 0),
                        pxy = truth * Eigen::Vector3d(0.03, 0.07, 0);
  const PickedFrame f = frame_from_points(o, px, pxy);
  ASSERT_TRUE(f.ok());
  EXPECT_LT(rotation_angle_between(f.T_ref_frame.R, truth.R), 1e-9);
  EXPECT_LT(translation_distance(f.T_ref_frame, truth), 1e-12);
  EXPECT_NEAR(f.T_ref_frame.R.determinant(), 1.0, 1e-12);
  EXPECT_LT((f.T_ref_frame.R.transpose() * f.T_ref_frame.R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(PenFrame, DegeneratePicksAreRefusedWithAClearMessage) {
  const Eigen::Vector3d o(0, 0, 0), px(0.1, 0, 0);
  FrameFromPointsParams params;
  params.expected_z = Eigen::Vector3d::UnitZ();
  const auto message = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const PickedFrame f = frame_from_points(a, b, c, params);
    EXPECT_FALSE(f.ok());
    return std::string(f.status.message());
  };
  EXPECT_NE(message(o, Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d(0, 0.1, 0)).find("too close"), std::string::npos);
  EXPECT_NE(message(o, px, Eigen::Vector3d(0.001, 0.005, 0)).find("too close"), std::string::npos);
  EXPECT_NE(message(o, px, Eigen::Vector3d(0.05, 0.005, 0)).find("collinear"), std::string::npos);
  EXPECT_NE(message(o, px, Eigen::Vector3d(-0.08, 0.004, 0)).find("collinear"), std::string::npos);
  EXPECT_NE(message(o, px, Eigen::Vector3d(0.03, -0.06, 0)).find("wrong handedness"), std::string::npos);
  EXPECT_NE(message(o, px, Eigen::Vector3d(std::nan(""), 0, 0)).find("not finite"), std::string::npos);
  // Without an expected z, the -y pick is a valid (flipped) frame.
  EXPECT_TRUE(frame_from_points(o, px, Eigen::Vector3d(0.03, -0.06, 0)).ok());
}

PickedFrame frame_of(const ThreePointPick& pick) {
  FrameFromPointsParams params;
  params.expected_z = Eigen::Vector3d::UnitZ();
  return frame_from_points(pick.points()[0], pick.points()[1], pick.points()[2], params);
}

// The pick script through the synthetic camera: world marker + pen, stillness, three points, Gram-Schmidt.
PickedFrame pick_through_camera(const PenWorld& world, double fps, int* points_picked) {
  const CameraIntrinsics camera;
  const PenMarkers markers;
  SyntheticPenCamera synthetic(camera, *vision::find_family("tag36h11"), markers);
  PenTracker tracker(camera, markers);
  ThreePointPick pick(stillness_for_fps(fps));
  for (int k = 0; k < static_cast<int>(kPickSeconds * fps); ++k) {
    const PickScriptFrame s = pick_script(world, k / fps);
    const PenObservation o = tracker.observe(
        synthetic.capture(world.T_cam_world, world.T_cam_world * s.T_world_pen, static_cast<std::uint64_t>(k + 1)));
    if (o.world_seen && o.pen_seen) {
      const Eigen::Vector3d tip = o.tip_world(world.tip_pen);
      (void)pick.push(&tip);
    } else {
      (void)pick.push(nullptr);
    }
  }
  *points_picked = pick.picked();
  return pick.done() ? frame_of(pick) : PickedFrame{};
}

TEST(PenFrame, PickedThroughTheSyntheticCameraMatchesTheTrueFrame) {
  const PenWorld world = pen_world();
  int picked = 0;
  const PickedFrame f = pick_through_camera(world, 15.0, &picked);
  ASSERT_EQ(picked, 3);
  ASSERT_TRUE(f.ok()) << f.status.message();
  EXPECT_LT(translation_distance(f.T_ref_frame, world.T_world_flange), 2e-3);
  EXPECT_LT(rotation_angle_between(f.T_ref_frame.R, world.T_world_flange.R), 0.5 * kDeg);
}

TEST(PenFrame, DegenerateScriptedPicksAreRefused) {
  // The script's tip positions with 0.5 mm noise (the camera path is covered above and by the CLI tests).
  const char* expected[] = {"collinear", "too close", "wrong handedness"};
  int i = 0;
  for (PickVariant v : {PickVariant::kCollinear, PickVariant::kTooClose, PickVariant::kWrongSide}) {
    const PenWorld world = pen_world(v);
    Noise noise(21);
    ThreePointPick pick(stillness_for_fps(30.0));
    for (int k = 0; k < static_cast<int>(kPickSeconds * 30.0); ++k) {
      const Eigen::Vector3d tip = pick_script(world, k / 30.0).T_world_pen * world.tip_pen + noise.gauss3(0.0005);
      (void)pick.push(&tip);
    }
    ASSERT_TRUE(pick.done()) << i;
    const PickedFrame f = frame_of(pick);
    EXPECT_FALSE(f.ok()) << i;
    EXPECT_NE(std::string(f.status.message()).find(expected[i]), std::string::npos) << f.status.message();
    ++i;
  }
  // The good picks pass the same path.
  const PenWorld world = pen_world();
  ThreePointPick pick(stillness_for_fps(30.0));
  for (int k = 0; k < static_cast<int>(kPickSeconds * 30.0); ++k) {
    const Eigen::Vector3d tip = pick_script(world, k / 30.0).T_world_pen * world.tip_pen;
    (void)pick.push(&tip);
  }
  ASSERT_TRUE(pick.done());
  const PickedFrame f = frame_of(pick);
  ASSERT_TRUE(f.ok());
  EXPECT_LT(translation_distance(f.T_ref_frame, world.T_world_flange), 1e-4);
}

}  // namespace
}  // namespace arkin::pen
