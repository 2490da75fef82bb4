#include "firmware_like/synthetic/demo_script.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "base/heap_guard.hpp"

namespace {

TEST(DemoScript, WalksThroughEveryCaseAndIsSmoothWhereTracked) {
  constexpr double kReach = 0.5;
  constexpr double kDt = 1.0 / 60.0;
  std::set<std::string> phases;
  int unreachable = 0, sensor_hidden = 0, base_hidden = 0;
  std::uint64_t allocations = 0;
  arkin::demo::ScriptedFrame previous = arkin::demo::demo_script(0.0, kReach);
  for (int i = 1; i < static_cast<int>(arkin::demo::kCycleSeconds / kDt); ++i) {
    const double t = i * kDt;
    arkin::heap_guard::arm();
    const auto frame = arkin::demo::demo_script(t, kReach);
    arkin::heap_guard::disarm();
    allocations += arkin::heap_guard::thread_allocations();
    unreachable += frame.target_reachable ? 0 : 1;
    sensor_hidden += frame.marker1_visible ? 0 : 1;
    base_hidden += frame.marker0_visible ? 0 : 1;
    // The commanded target moves at hand speed (< 2 m/s) except at phase boundaries the script jumps on purpose.
    const double speed = (frame.T_base_target.t - previous.T_base_target.t).norm() / kDt;
    if (std::string(frame.phase) == previous.phase) {
      EXPECT_LT(speed, 2.0) << "t=" << t << " phase " << frame.phase;
    }
    // Markers are in front of the camera.
    EXPECT_GT(frame.T_cam_marker0.t.z(), 0.3);
    EXPECT_GT(frame.T_cam_marker1.t.z(), 0.2) << "t=" << t;
    phases.insert(frame.phase);
    previous = frame;
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(unreachable, 30);
  EXPECT_GT(sensor_hidden, 100);
  EXPECT_GT(base_hidden, 50);
  for (const char* phase : {"circle", "figure-eight", "unreachable excursion", "marker 1 occluded", "jump",
                            "marker 0 occluded", "through the singular pose"}) {
    EXPECT_TRUE(phases.count(phase)) << phase;
  }
}

TEST(DemoScript, MarkerOneSitsAboveTheToolPoint) {
  const auto frame = arkin::demo::demo_script(1.0, 0.5);
  const arkin::Pose3 T_base_marker1 = frame.T_cam_marker0.inverse() * frame.T_cam_marker1;
  // Tool z points down; the tool point is 2 cm above marker 1's face, which faces up.
  EXPECT_NEAR((T_base_marker1.t - frame.T_base_target.t).norm(), 0.02, 1e-9);
  EXPECT_NEAR(frame.T_base_target.t.z() - T_base_marker1.t.z(), 0.02, 1e-9);
  EXPECT_GT(T_base_marker1.R(2, 2), 0.99);
  // The camera sees the marker face (its z axis points towards the camera).
  EXPECT_LT(frame.T_cam_marker1.R.col(2).dot(frame.T_cam_marker1.t.normalized()), -0.3);
  EXPECT_LT(frame.T_cam_marker0.R.col(2).dot(frame.T_cam_marker0.t.normalized()), -0.3);
}

TEST(DemoScript, Deterministic) {
  const auto a = arkin::demo::demo_script(7.31, 0.5);
  const auto b = arkin::demo::demo_script(7.31 + arkin::demo::kCycleSeconds, 0.5);
  EXPECT_LT((a.T_cam_marker1.t - b.T_cam_marker1.t).norm(), 1e-9);
}

}  // namespace
