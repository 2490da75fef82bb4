#include "hal/safety/command_gate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "base/heap_guard.hpp"

namespace {

using namespace arkin::hal;

GateModel two_joints() {
  GateModel m;
  m.joints = 2;
  m.limits[0] = {-1.0, 1.0, 0.5, 2.0};
  m.limits[1] = {-2.0, 2.0, 1.0, 4.0};
  m.period_ns = 4'000'000;
  return m;
}

constexpr std::int64_t kPeriod = 4'000'000;

// From rest the braking cap brings each joint onto the target: braking by a_max dt per cycle lands exactly on it
// (the cap's whole-step profile; the continuous sqrt(2 a d) would need a last step of up to 1.125 a_max).
TEST(CommandGate, StepRequestIsVelocityAndAccelerationLimitedAndArrivesWithoutOvershoot) {
  const GateModel m = two_joints();
  GateState s;
  gate_reset(m, s, JointArray{});
  const double dt = 0.004;
  JointArray out{}, request{};
  request[0] = 0.8;
  request[1] = -1.5;
  double previous[2] = {0, 0}, previous_v[2] = {0, 0};
  for (int k = 0; k < 2000; ++k) {
    const std::int64_t now = k * kPeriod;
    gate_targets(m, s, request, now, now, out);
    for (int j = 0; j < 2; ++j) {
      const double v = (out[j] - previous[j]) / dt;
      EXPECT_LE(std::fabs(v), m.limits[j].v_max * (1 + 1e-9)) << "joint " << j << " cycle " << k;
      EXPECT_LE(std::fabs(v - previous_v[j]), m.limits[j].a_max * dt * (1 + 1e-9)) << "joint " << j << " cycle " << k;
      EXPECT_LE(std::fabs(out[j]), std::fabs(request[j]) + 1e-12) << "joint " << j << " cycle " << k;
      previous[j] = out[j];
      previous_v[j] = v;
    }
  }
  EXPECT_DOUBLE_EQ(out[0], 0.8);
  EXPECT_DOUBLE_EQ(out[1], -1.5);
}

// A target that lands just ahead of a joint moving at speed cannot be reached without braking harder than a_max:
// the gate overshoots it within the joint's braking distance and comes back, never over a_max (it used to snap
// onto the target: 2 rad/s to rest in two 4 ms cycles, 312 rad/s^2 against an 8 rad/s^2 limit).
TEST(CommandGate, ATargetJustAheadOfAMovingJointIsReachedWithinTheAccelerationLimit) {
  GateModel m;
  m.joints = 1;
  m.limits[0] = {-3.0, 3.0, 2.5, 8.0};
  m.period_ns = kPeriod;
  const double dt = 0.004, v_cruise = 2.0;
  for (const double ahead : {0.0, 0.005, 0.05, 0.2}) {
    GateState s;
    JointArray out{}, request{};
    request[0] = -2.5;
    gate_reset(m, s, request);
    double previous = -2.5, previous_v = 0.0, worst_dv = 0.0, landing = 0.0, farthest = 0.0;
    int k = 0;
    for (; k < 400; ++k) {  // a target moving at 2 rad/s: the joint cruises behind it
      request[0] = -2.5 + v_cruise * dt * k;
      gate_targets(m, s, request, k * kPeriod, k * kPeriod, out);
      previous_v = (out[0] - previous) / dt;
      previous = out[0];
      if (out[0] > 0.0) break;
    }
    ASSERT_NEAR(previous_v, v_cruise, 1e-6) << "cruising";
    landing = previous + ahead;
    request[0] = landing;  // the target stops just ahead of the moving joint
    for (int n = 0; n < 1000; ++n, ++k) {
      gate_targets(m, s, request, k * kPeriod, k * kPeriod, out);
      const double v = (out[0] - previous) / dt;
      worst_dv = std::max(worst_dv, std::fabs(v - previous_v));
      farthest = std::max(farthest, out[0] - landing);
      previous_v = v;
      previous = out[0];
    }
    EXPECT_LE(worst_dv, m.limits[0].a_max * dt * (1 + 1e-9)) << ahead << " rad ahead";
    EXPECT_DOUBLE_EQ(out[0], landing) << ahead << " rad ahead: it ends on the target";
    EXPECT_LE(farthest, v_cruise * v_cruise / (2 * m.limits[0].a_max) + v_cruise * dt) << ahead << " rad ahead";
  }
}

TEST(CommandGate, OutOfLimitAndNonFiniteRequestsNeverPass) {
  const GateModel m = two_joints();
  GateState s;
  gate_reset(m, s, JointArray{});
  JointArray out{}, request{};
  request[0] = 50.0;
  request[1] = std::numeric_limits<double>::quiet_NaN();
  std::uint32_t all = 0;
  for (int k = 0; k < 3000; ++k) {
    all |= gate_targets(m, s, request, k * kPeriod, k * kPeriod, out);
    ASSERT_TRUE(std::isfinite(out[0]) && std::isfinite(out[1]));
    ASSERT_LE(out[0], 1.0);
    ASSERT_GE(out[0], -1.0);
  }
  EXPECT_DOUBLE_EQ(out[0], 1.0);
  EXPECT_DOUBLE_EQ(out[1], 0.0);  // the NaN joint holds its last valid request
  EXPECT_TRUE(all & kGateClampedToLimits);
  EXPECT_TRUE(all & kGateNonFinite);
  EXPECT_EQ(s.clamped, 3000u);
  EXPECT_EQ(s.non_finite, 3000u);
}

TEST(CommandGate, StaleRequestHoldsThenDeceleratesToRest) {
  GateModel m = two_joints();
  m.stale_hold_ns = 20 * kPeriod;
  m.stale_stop_ns = 40 * kPeriod;
  GateState s;
  gate_reset(m, s, JointArray{});
  JointArray out{}, request{};
  request[0] = 1.0;
  // Fresh requests for 10 cycles: the joint accelerates toward 1.0.
  for (int k = 0; k < 10; ++k) gate_targets(m, s, request, k * kPeriod, k * kPeriod, out);
  EXPECT_GT(s.velocity[0], 0.0);
  // The producer stops updating: its last request (stamped at cycle 9) is still fresh for 20 periods.
  for (int k = 10; k < 30; ++k) gate_targets(m, s, request, 9 * kPeriod, k * kPeriod, out);
  // Then stale: whatever the slot holds now is ignored, the last valid request is held.
  JointArray garbage{};
  garbage[0] = -1.0;
  std::uint32_t flags = 0;
  double last = out[0];
  for (int k = 30; k < 49; ++k) {
    flags |= gate_targets(m, s, garbage, 9 * kPeriod, k * kPeriod, out);
    EXPECT_GE(out[0], last - 1e-12);  // still toward 1.0, never toward the stale garbage
    last = out[0];
  }
  EXPECT_TRUE(flags & kGateStaleHold);
  EXPECT_GT(s.velocity[0], 0.0);
  flags = 0;
  for (int k = 49; k < 200; ++k) {
    flags |= gate_targets(m, s, garbage, 9 * kPeriod, k * kPeriod, out);
    EXPECT_GE(out[0], last - 1e-12);  // decelerates forward, never reverses
    last = out[0];
  }
  EXPECT_TRUE(flags & kGateStaleStop);
  EXPECT_DOUBLE_EQ(s.velocity[0], 0.0);
}

TEST(CommandGate, CycleDoesNotAllocate) {
  const GateModel m = two_joints();
  GateState s;
  gate_reset(m, s, JointArray{});
  JointArray out{}, request{};
  request[0] = 0.3;
  arkin::heap_guard::Scope guard;
  for (int k = 0; k < 1000; ++k) gate_targets(m, s, request, k * kPeriod, k * kPeriod, out);
  gate_stop(m, s, out);
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
