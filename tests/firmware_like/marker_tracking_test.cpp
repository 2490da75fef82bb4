#include "firmware_like/loop/marker_tracking.hpp"

#include <gtest/gtest.h>

#include "base/heap_guard.hpp"

namespace {

using arkin::Pose3;
using arkin::tracking::BaseState;
using arkin::tracking::SensorState;

constexpr std::int64_t kFrame = 16'666'667;  // 60 fps

Pose3 at(double x) {
  return Pose3::translation(Eigen::Vector3d(x, 0.0, 0.5));
}

TEST(BaseTracker, HoldsThenLoses) {
  arkin::tracking::BaseTracker base(1'000'000'000);
  EXPECT_EQ(base.update(std::nullopt, 0), BaseState::kNeverSeen);
  EXPECT_FALSE(base.usable());
  EXPECT_EQ(base.update(at(0.1), kFrame), BaseState::kTracking);
  EXPECT_EQ(base.update(std::nullopt, kFrame + 500'000'000), BaseState::kHolding);
  EXPECT_TRUE(base.usable());
  EXPECT_NEAR(base.pose().t.x(), 0.1, 1e-12);
  EXPECT_EQ(base.update(std::nullopt, kFrame + 1'000'000'001), BaseState::kLost);
  EXPECT_FALSE(base.usable());
  EXPECT_EQ(base.update(at(0.2), kFrame + 1'100'000'000), BaseState::kTracking);
  Pose3 nan = at(0.3);
  nan.t.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(base.update(nan, kFrame + 1'200'000'000), BaseState::kHolding);  // NaN counts as not seen
  EXPECT_NEAR(base.pose().t.x(), 0.2, 1e-12);
}

TEST(SensorTracker, FollowsPlausibleMotionRejectsJumps) {
  arkin::tracking::SensorTracker sensor({2.0, 12.566});
  arkin::heap_guard::Scope guard;
  std::int64_t t = 0;
  EXPECT_EQ(sensor.update(at(0.0), t), SensorState::kTracking);
  // 1 m/s: 16.7 mm per frame, accepted.
  for (int i = 1; i <= 10; ++i) {
    t += kFrame;
    EXPECT_EQ(sensor.update(at(0.0166 * i), t), SensorState::kTracking);
  }
  // 30 cm in one frame (18 m/s): rejected, the old pose stays.
  t += kFrame;
  EXPECT_EQ(sensor.update(at(0.466), t), SensorState::kJumpRejected);
  EXPECT_NEAR(sensor.pose().t.x(), 0.166, 1e-9);
  EXPECT_EQ(sensor.jumps_rejected(), 1u);
  // A flipped orientation at the same place: also a jump.
  t += kFrame;
  Pose3 flipped = at(0.166);
  flipped.R = Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_EQ(sensor.update(flipped, t), SensorState::kJumpRejected);
  // Lost: held.
  t += kFrame;
  EXPECT_EQ(sensor.update(std::nullopt, t), SensorState::kHeld);
  EXPECT_NEAR(sensor.pose().t.x(), 0.166, 1e-9);
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(SensorTracker, ReacquiresAfterConsistentFramesAtTheNewPlace) {
  arkin::tracking::SensorTracker sensor({2.0, 12.566});
  std::int64_t t = 0;
  sensor.update(at(0.0), t);
  // The hand moved 40 cm while the marker was hidden; it reappears there and stays.
  for (int i = 1; i < arkin::tracking::SensorTracker::kReacquireFrames; ++i) {
    t += kFrame;
    EXPECT_EQ(sensor.update(at(0.4), t), SensorState::kJumpRejected) << i;
  }
  t += kFrame;
  EXPECT_EQ(sensor.update(at(0.4), t), SensorState::kTracking);
  EXPECT_NEAR(sensor.pose().t.x(), 0.4, 1e-12);
  // Alternating outliers never accumulate into a re-acquisition.
  for (int i = 0; i < 20; ++i) {
    t += kFrame;
    EXPECT_EQ(sensor.update(at(i % 2 == 0 ? 1.0 : -1.0), t), SensorState::kJumpRejected);
  }
  EXPECT_NEAR(sensor.pose().t.x(), 0.4, 1e-12);
}

}  // namespace
