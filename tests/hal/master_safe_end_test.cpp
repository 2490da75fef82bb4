// The master against ordinary real-drive behaviour and its safe ends: the master heartbeat from the first NMT
// command, a failed bring-up that leaves nothing enabled, a normal end that raises no EMCY 0x8130, a late
// master that does not blame its drives, lost TPDOs tolerated up to a limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <string>

#include "hal/canopen/cob_id.hpp"
#include "hal/cia402/drive_state.hpp"
#include "hal/stream/stream_session.hpp"
#include "loopback_rig.hpp"

namespace {

using namespace arkin::hal;
using arkin::hal::testing::LoopbackRig;

bool is_master_heartbeat(const CanFrame& f) {
  return f.id == canopen::heartbeat_id(0x7F);
}
bool is_heartbeat_emcy(const CanFrame& f) {
  return (f.id & 0x780) == canopen::kEmcyBase && f.id != canopen::kSync && f.len == 8 &&
         get_u16(f, 0) == canopen::kEmcyHeartbeat;
}

void expect_nothing_enabled(const LoopbackRig& rig) {
  for (std::size_t j = 0; j < rig.arm->nodes(); ++j) {
    EXPECT_NE(rig.arm->node(j).state(), cia402::DriveState::kOperationEnabled) << "node " << rig.arm->node(j).id();
    EXPECT_NE(rig.arm->node(j).nmt(), canopen::NmtState::kOperational) << "node " << rig.arm->node(j).id();
  }
}

// The arm alone, with no master on the bus, for `ns`: what a drive does once the master is gone.
void run_arm_alone(LoopbackRig& rig, std::int64_t ns) {
  for (std::int64_t t = 0; t < ns; t += 1'000'000) rig.step_arm(rig.now + t);
  rig.now += ns;
}

TEST(MasterSafeEnd, MasterHeartbeatRunsFromTheFirstNmtCommandThroughBringUp) {
  LoopbackRig rig;
  ASSERT_TRUE(rig.up().ok);
  const auto first_nmt = std::find_if(rig.seen.begin(), rig.seen.end(), [](const CanFrame& f) { return f.id == 0; });
  const auto first_sdo = std::find_if(rig.seen.begin(), rig.seen.end(),
                                      [](const CanFrame& f) { return (f.id & 0x780) == canopen::kSdoRxBase; });
  const auto first_hb = std::find_if(rig.seen.begin(), rig.seen.end(), is_master_heartbeat);
  ASSERT_NE(first_hb, rig.seen.end());
  EXPECT_LT(first_nmt, first_hb);
  EXPECT_LT(first_hb, first_sdo) << "the drives hear the master before they are configured to watch it";
  EXPECT_GE(std::count_if(rig.seen.begin(), rig.seen.end(), is_master_heartbeat), 2);
}

TEST(MasterSafeEnd, FailedBringUpLeavesNoDriveEnabledAndNoneWatchingTheMaster) {
  // Node 7 of 7 is missing: nodes 1-6 were found, but nothing may stay configured to expect the master.
  LoopbackRig rig;
  rig.config = default_bus_config(1, 7, LoopbackRig::kPeriod);
  rig.config.boot_timeout_ns = 100'000'000;
  const BringUpResult r = rig.up();
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("node(s): 7"), std::string::npos) << r.error;
  expect_nothing_enabled(rig);
  rig.seen.clear();
  run_arm_alone(rig, 2'000'000'000);
  EXPECT_EQ(std::count_if(rig.seen.begin(), rig.seen.end(), is_heartbeat_emcy), 0);
}

TEST(MasterSafeEnd, NormalEndDisablesEveryDriveAndRaisesNoHeartbeatEmcy) {
  LoopbackRig rig;
  StreamOptions options;
  options.simulated_time = true;
  options.hold_cycles = 100;
  const StreamReport report =
      run_stream(rig.config, rig.master(), nullptr, options, [&](std::int64_t t) { rig.step_arm(t); });
  ASSERT_TRUE(report.ok()) << format_report(report);
  EXPECT_TRUE(report.shut_down.ok);
  EXPECT_EQ(report.shut_down.log.size(), rig.config.nodes);
  expect_nothing_enabled(rig);
  rig.seen.clear();
  rig.now = 1'000'000'000'000;  // long after: the drives no longer watch the master
  run_arm_alone(rig, 2'000'000'000);
  EXPECT_EQ(std::count_if(rig.seen.begin(), rig.seen.end(), is_heartbeat_emcy), 0);
}

TEST(MasterSafeEnd, OperatorStopQuickStopsThenEndsSafely) {
  LoopbackRig rig;
  std::atomic<bool> stop{true};
  StreamOptions options;
  options.simulated_time = true;
  options.hold_cycles = 1000;
  options.stop_requested = &stop;
  const StreamReport report =
      run_stream(rig.config, rig.master(), nullptr, options, [&](std::int64_t t) { rig.step_arm(t); });
  EXPECT_EQ(report.safe_stop, SafeStopReason::kOperatorStop);
  EXPECT_TRUE(report.ok()) << "a stop the operator asked for is a normal end";
  EXPECT_LT(report.cycles, 100u);
  EXPECT_TRUE(report.shut_down.ok);
  expect_nothing_enabled(rig);
}

TEST(MasterSafeEnd, ALateMasterDoesNotBlameItsDrives) {
  // The master's thread is 300 ms late (a loaded host): the drives kept sending heartbeats meanwhile.
  LoopbackRig rig;
  ASSERT_TRUE(rig.up().ok);
  const std::function<void(std::int64_t)> peer = [&](std::int64_t t) { rig.step_arm(t); };
  JointArray hold = rig.measured();
  for (int k = 0; k < 30; ++k) {
    rig.now += LoopbackRig::kPeriod;
    (void)cycle_with_peer(rig.config, rig.ws, rig.master(), hold, rig.now, rig.now, peer);
  }
  rig.now += 300'000'000;
  for (int k = 0; k < 30; ++k) {
    (void)cycle_with_peer(rig.config, rig.ws, rig.master(), hold, rig.now, rig.now, peer);
    rig.now += LoopbackRig::kPeriod;
  }
  EXPECT_EQ(rig.ws.safe_stop, SafeStopReason::kNone)
      << to_string(rig.ws.safe_stop) << " node " << rig.ws.safe_stop_node;
}

TEST(MasterSafeEnd, LostTpdosAreToleratedUpToTheLimitInARow) {
  LoopbackRig rig;
  rig.config.lost_tpdo_limit = 5;
  ASSERT_TRUE(rig.up().ok);
  const JointArray hold = rig.measured();
  for (int k = 0; k < 10; ++k) rig.cycle(hold);
  // Node 3's TPDOs do not reach the master: 4 in a row are tolerated, the 5th stops.
  arkin::StaticVector<CanFilter, limits::kMaxFilters> without3;
  for (const CanFilter& f : master_filters(rig.config)) {
    if (f.id != canopen::tpdo1_id(3)) (void)without3.push_back(f);
  }
  const auto all = master_filters(rig.config);
  for (int round = 0; round < 3; ++round) {
    (void)rig.master().set_filters(without3.data(), without3.size());
    for (int k = 0; k < 4; ++k) rig.cycle(hold);
    (void)rig.master().set_filters(all.data(), all.size());
    for (int k = 0; k < 3; ++k) rig.cycle(hold);
  }
  EXPECT_EQ(rig.ws.safe_stop, SafeStopReason::kNone);
  EXPECT_GE(rig.ws.counters.tpdo_late, 12u);
  (void)rig.master().set_filters(without3.data(), without3.size());
  for (int k = 0; k < 6; ++k) rig.cycle(hold);
  EXPECT_EQ(rig.ws.safe_stop, SafeStopReason::kTpdoLost);
  EXPECT_EQ(rig.ws.safe_stop_node, 3);
}

// A drive that answers late during the safe end (a loaded drive, or a gateway that stalls): the arm stops
// processing for `freeze_ns` from the master's first statusword read of node `node` after streaming began.
struct StallAtSafeEnd {
  LoopbackRig& rig;
  int node;
  std::int64_t freeze_ns;
  std::size_t syncs_before = 50;
  std::size_t syncs = 0;
  std::int64_t frozen_until = -1;
  void operator()(std::int64_t t) {
    const std::size_t before = rig.seen.size();
    rig.observe();
    for (std::size_t i = before; i < rig.seen.size(); ++i) {
      const CanFrame& f = rig.seen[i];
      if (f.id == canopen::kSync) ++syncs;
      const bool reads_statusword =
          f.id == canopen::sdo_rx_id(node) && f.data[0] == 0x40 && get_u16(f, 1) == cia402::kStatusword;
      if (frozen_until < 0 && syncs >= syncs_before && reads_statusword) frozen_until = t + freeze_ns;
    }
    if (frozen_until >= 0 && t < frozen_until) return;
    rig.step_arm(t);
  }
};

TEST(MasterSafeEnd, ALateSdoReplyAtTheSafeEndIsRetriedAndAStaleOneIgnored) {
  // 300 ms of silence, longer than the 200 ms SDO timeout: the first read times out and is retried; the drive's
  // late answer to it then arrives during the next request and must not be taken for that request's answer.
  LoopbackRig rig;
  StallAtSafeEnd stall{rig, 5, 300'000'000};
  StreamOptions options;
  options.simulated_time = true;
  options.hold_cycles = 100;
  const StreamReport report = run_stream(rig.config, rig.master(), nullptr, options, std::ref(stall));
  ASSERT_GE(stall.frozen_until, 0) << "the stall never started";
  EXPECT_TRUE(report.shut_down.ok) << format_report(report);
  expect_nothing_enabled(rig);
  EXPECT_GE(report.master.sdo_stale, 1u) << "the late reply was not recognised as stale";
}

TEST(MasterSafeEnd, ADriveThatCannotBeConfirmedDisabledKeepsWatchingTheMaster) {
  // The arm stalls for 3 s from node 5's first safe-end read: the master cannot confirm nodes 5 and 6 disabled.
  // It must not switch their heartbeat consumers off, so that the drives stop themselves once it is silent.
  LoopbackRig rig;
  StallAtSafeEnd stall{rig, 5, 3'000'000'000};
  StreamOptions options;
  options.simulated_time = true;
  options.hold_cycles = 100;
  const StreamReport report = run_stream(rig.config, rig.master(), nullptr, options, std::ref(stall));
  ASSERT_GE(stall.frozen_until, 0) << "the stall never started";
  EXPECT_FALSE(report.shut_down.ok) << "an unconfirmed drive must be reported";
  const std::string log = format_report(report);
  EXPECT_NE(log.find("heartbeat consumer left on"), std::string::npos) << log;
  // The drives come back, hear the queued requests, then no master: their heartbeat consumers trip.
  rig.now = stall.frozen_until;
  run_arm_alone(rig, 3'000'000'000);
  expect_nothing_enabled(rig);
}

}  // namespace
