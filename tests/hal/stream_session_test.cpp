#include "hal/stream/stream_session.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "base/heap_guard.hpp"
#include "hal/can/loopback_bus.hpp"
#include "hal/virtual_arm/virtual_arm.hpp"

namespace {

using namespace arkin::hal;

TargetTrajectory wave(std::size_t joints, double seconds, double dt) {
  TargetTrajectory tr;
  tr.joints = joints;
  for (double t = 0.0; t <= seconds + 1e-12; t += dt) {
    JointArray q{};
    for (std::size_t j = 0; j < joints; ++j) q[j] = 0.3 + 0.5 * std::sin(1.5 * t + 0.7 * static_cast<double>(j));
    tr.t_s.push_back(t);
    tr.q.push_back(q);
  }
  return tr;
}

struct Session {
  std::unique_ptr<LoopbackBus> bus = std::make_unique<LoopbackBus>(2);
  CanBusConfig config = default_bus_config(1, 6, 2'000'000);
  std::unique_ptr<VirtualArm> arm;
  Session() {
    const auto mf = master_filters(config);
    (void)bus->endpoint(0).set_filters(mf.data(), mf.size());
    arm = std::make_unique<VirtualArm>(default_arm_model(1, 6), bus->endpoint(1));
  }
  StreamReport run(const TargetTrajectory* tr, StreamOptions options) {
    options.simulated_time = true;
    return run_stream(config, bus->endpoint(0), tr, options, [this](std::int64_t t) { arm->step(t); });
  }
};

TEST(StreamSession, TrajectoryIsStreamedAndTrackedWithoutLossOrAllocation) {
  ASSERT_TRUE(arkin::heap_guard::active());
  Session s;
  const TargetTrajectory tr = wave(6, 2.0, 0.01);
  std::uint64_t allocations = 99;
  StreamOptions options;
  options.on_freeze = [] { arkin::heap_guard::arm(); };
  options.on_unfreeze = [&] {
    allocations = arkin::heap_guard::thread_allocations();
    arkin::heap_guard::disarm();
  };
  const StreamReport r = s.run(&tr, options);
  ASSERT_TRUE(r.brought_up) << r.bring_up.error;
  EXPECT_TRUE(r.ok()) << format_report(r);
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(r.tpdo_lost, 0u);
  EXPECT_EQ(r.master.tpdo_late, 0u);
  EXPECT_EQ(r.transport.enobufs, 0u);
  EXPECT_EQ(r.period_min_ns, 2'000'000);
  EXPECT_EQ(r.period_max_ns, 2'000'000);
  // 2 s of trajectory at 2 ms + the lead-in + 100 settle cycles.
  EXPECT_GE(r.cycles, 1000u + 100u);
  EXPECT_LE(r.cycles, 1000u + 100u + 1000u);
  EXPECT_LT(r.final_tracking_error_rad, 1e-4);
  for (std::size_t j = 0; j < 6; ++j) EXPECT_NEAR(r.final_positions[j], tr.q.back()[j], 1e-4) << "joint " << j;
  const std::string json = report_json(r);
  EXPECT_NE(json.find("\"tpdo_lost\": 0"), std::string::npos);
}

TEST(StreamSession, HoldKeepsThePresentPosition) {
  Session s;
  StreamOptions options;
  options.hold_cycles = 300;
  const StreamReport r = s.run(nullptr, options);
  ASSERT_TRUE(r.ok()) << format_report(r);
  EXPECT_EQ(r.cycles, 300u);
  EXPECT_EQ(r.master.sync_sent, 300u);
  EXPECT_NEAR(r.final_positions[2], (2000.0 - 5000.0) / 100000.0, 1e-4);  // 2000 counts, 5000 offset
  EXPECT_LT(r.final_tracking_error_rad, 1e-4);
}

TEST(StreamSession, TrajectoryWithWrongJointCountIsRefused) {
  Session s;
  const TargetTrajectory tr = wave(4, 0.1, 0.01);
  const StreamReport r = s.run(&tr, StreamOptions{});
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.bring_up.error.find("trajectory has 4 joints"), std::string::npos);
}

}  // namespace
