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

TEST(CommandGate, StepRequestIsVelocityAndAccelerationLimitedAndArrivesWithoutOvershoot) {
  const GateModel m = two_joints();
  GateState s;
  gate_reset(m, s, JointArray{});
  const double dt = 0.004;
  JointArray out{}, request{};
  request[0] = 0.8;
  request[1] = -1.5;
  double previous[2] = {0, 0}, previous_v[2] = {0, 0};
  int arrival_violations = 0;
  for (int k = 0; k < 2000; ++k) {
    const std::int64_t now = k * kPeriod;
    gate_targets(m, s, request, now, now, out);
    for (int j = 0; j < 2; ++j) {
      const double v = (out[j] - previous[j]) / dt;
      EXPECT_LE(std::fabs(v), m.limits[j].v_max * (1 + 1e-9)) << "joint " << j << " cycle " << k;
      if (std::fabs(v - previous_v[j]) > m.limits[j].a_max * dt * (1 + 1e-6)) ++arrival_violations;
      EXPECT_LE(std::fabs(out[j]), j == 0 ? 0.8 + 1e-12 : 1.5 + 1e-12);  // never beyond the request
      previous[j] = out[j];
      previous_v[j] = v;
    }
  }
  EXPECT_DOUBLE_EQ(out[0], 0.8);
  EXPECT_DOUBLE_EQ(out[1], -1.5);
  // Discrete braking ends exactly on the target; at most the arrival step of each joint may brake harder.
  EXPECT_LE(arrival_violations, 2);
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
