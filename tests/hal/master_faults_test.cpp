#include <gtest/gtest.h>
#include <linux/can/error.h>

#include "hal/canopen/cob_id.hpp"
#include "hal/cia402/drive_state.hpp"
#include "loopback_rig.hpp"

namespace {

using namespace arkin::hal;
using arkin::hal::testing::LoopbackRig;

JointArray hold_at(const LoopbackRig& rig) {
  return rig.ws.gated;
}

TEST(MasterFaults, LostHeartbeatQuickStopsAndNamesTheNodeThenBringUpRecovers) {
  LoopbackRig rig;
  rig.config.lost_tpdo_limit = 1000;  // the heartbeat, not the TPDOs (LostTpdosAreTolerated...), finds the dead arm
  ASSERT_TRUE(rig.up().ok);
  JointArray request = hold_at(rig);
  for (int k = 0; k < 50; ++k) ASSERT_FALSE(rig.cycle(request).safe_stop);
  rig.arm_alive = false;  // the arm process dies
  rig.seen.clear();
  int cycles_to_stop = 0;
  while (!rig.cycle(request).safe_stop && cycles_to_stop < 1000) ++cycles_to_stop;
  EXPECT_EQ(rig.ws.safe_stop, SafeStopReason::kHeartbeatLost);
  EXPECT_GE(rig.ws.safe_stop_node, 1);  // the first drive whose heartbeat timed out
  EXPECT_LE(rig.ws.safe_stop_node, 6);
  // Detected within the heartbeat timeout (+ one drive heartbeat period + a cycle), not later.
  const std::int64_t bound = (rig.config.heartbeat_timeout_ns + 50'000'000) / LoopbackRig::kPeriod + 2;
  EXPECT_LE(cycles_to_stop, bound);
  EXPECT_GT(rig.ws.counters.tpdo_late, 0u);
  EXPECT_GT(tpdo_lost(rig.config, rig.ws), 0u);
  // From then on the RPDOs command quick stop.
  for (int k = 0; k < 20; ++k) rig.cycle(request);
  for (std::size_t j = 0; j < 6; ++j) EXPECT_TRUE(rig.ws.nodes[j].heartbeat_lost) << "node " << j + 1;
  const CanFrame* last_rpdo = nullptr;
  for (const CanFrame& f : rig.seen) {
    if (f.id == canopen::rpdo1_id(1)) last_rpdo = &f;
  }
  ASSERT_NE(last_rpdo, nullptr);
  EXPECT_EQ(get_u16(*last_rpdo, 0), cia402::kCmdQuickStop);

  // Documented recovery: the arm restarts (power-on state), the master runs the bring-up again.
  rig.restart_arm();
  const BringUpResult again = rig.up();
  ASSERT_TRUE(again.ok) << again.error;
  EXPECT_EQ(rig.ws.safe_stop, SafeStopReason::kNone);
  request = hold_at(rig);
  request[0] += 0.2;
  for (int k = 0; k < 200; ++k) ASSERT_FALSE(rig.cycle(request).safe_stop);
  EXPECT_NEAR(rig.measured()[0], request[0], 1e-3);
}

TEST(MasterFaults, EmcyFromADriveStopsTheStream) {
  LoopbackRig rig;
  ASSERT_TRUE(rig.up().ok);
  const JointArray request = hold_at(rig);
  rig.cycle(request);
  CanFrame emcy = make_frame(canopen::emcy_id(3), {0x10, 0x32, 0x01, 0, 0, 0, 0, 0});  // 0x3210 overvoltage
  ASSERT_TRUE(rig.spy().send(emcy).is_ok());
  EXPECT_TRUE(rig.cycle(request).safe_stop);
  EXPECT_EQ(rig.ws.safe_stop, SafeStopReason::kEmergency);
  EXPECT_EQ(rig.ws.safe_stop_node, 3);
  EXPECT_EQ(rig.ws.safe_stop_code, 0x3210);
  rig.cycle(request);
  // The drives received quick stop and went there.
  for (std::size_t j = 0; j < 6; ++j) EXPECT_EQ(rig.arm->node(j).state(), cia402::DriveState::kQuickStopActive);
}

TEST(MasterFaults, GarbageFramesAreCountedFilteredAndHarmless) {
  LoopbackRig rig;
  ASSERT_TRUE(rig.up().ok);
  const JointArray request = hold_at(rig);
  rig.cycle(request);
  ASSERT_TRUE(rig.spy().send(make_frame(canopen::tpdo1_id(2), {0xDE, 0xAD})).is_ok());  // wrong length
  ASSERT_TRUE(rig.spy().send(make_frame(canopen::heartbeat_id(4), {0x55})).is_ok());    // no NMT state
  ASSERT_TRUE(rig.spy().send(make_frame(canopen::sdo_tx_id(5), {0x43, 0, 0x10, 0, 1, 2, 3, 4})).is_ok());  // unasked
  ASSERT_TRUE(rig.spy().send(make_frame(0x123, {1, 2, 3})).is_ok());                                       // unused id
  ASSERT_TRUE(rig.spy().send(make_frame(0x7E5, {0})).is_ok());  // LSS, unused
  for (int k = 0; k < 20; ++k) ASSERT_FALSE(rig.cycle(request).safe_stop);
  EXPECT_EQ(rig.ws.counters.malformed, 2u);
  EXPECT_EQ(rig.ws.counters.unexpected, 0u);
  EXPECT_EQ(rig.ws.counters.sdo_stale, 1u);  // the unasked SDO reply passes the filter and is counted stale
  EXPECT_EQ(rig.master().filtered(), 2u);    // the unused ids never reached the master
  EXPECT_EQ(rig.ws.counters.tpdo_late, 0u);
  rig.drain();
  EXPECT_EQ(tpdo_lost(rig.config, rig.ws), 0u);
  // The arm ignores garbage aimed at it too (a 2-byte RPDO -> EMCY "PDO length", target unchanged).
  const std::int32_t before = rig.arm->node(0).target_counts();
  ASSERT_TRUE(rig.spy().send(make_frame(canopen::rpdo1_id(1), {0x0F, 0x00})).is_ok());
  rig.step_arm(rig.now);
  EXPECT_EQ(rig.arm->node(0).counters().bad_pdos, 1u);
  EXPECT_EQ(rig.arm->node(0).target_counts(), before);
}

TEST(MasterFaults, ErrorFramesAreCountedAndBusOffStops) {
  LoopbackRig rig;
  ASSERT_TRUE(rig.up().ok);
  const JointArray request = hold_at(rig);
  rig.bus->inject_error(2, CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_WARNING, 0, 0, 0, 0, 0, 0});
  EXPECT_FALSE(rig.cycle(request).safe_stop);
  EXPECT_TRUE(rig.master().bus_status().error_warning);
  EXPECT_EQ(rig.master().counters().error_frames, 1u);
  rig.bus->inject_error(2, CAN_ERR_BUSOFF, {});
  EXPECT_TRUE(rig.cycle(request).safe_stop);
  EXPECT_EQ(rig.ws.safe_stop, SafeStopReason::kBusOff);
}

TEST(MasterFaults, OutOfLimitTargetNeverReachesTheBus) {
  LoopbackRig rig;
  ASSERT_TRUE(rig.up().ok);
  rig.seen.clear();
  JointArray request = hold_at(rig);
  request[0] = 40.0;   // far beyond q_max = 2.9
  request[1] = -40.0;  // joint 2 is reversed: beyond q_min
  for (int k = 0; k < 1500; ++k) ASSERT_FALSE(rig.cycle(request).safe_stop);
  const std::int32_t max0 = cia402::to_counts(rig.config.drives[0].scaling, 2.9);
  const std::int32_t max1 = cia402::to_counts(rig.config.drives[1].scaling, -2.9);
  int rpdos = 0;
  for (const CanFrame& f : rig.seen) {
    if (f.id == canopen::rpdo1_id(1)) {
      ++rpdos;
      ASSERT_LE(static_cast<std::int32_t>(get_u32(f, 2)), max0);
    }
    if (f.id == canopen::rpdo1_id(2)) {
      ASSERT_LE(static_cast<std::int32_t>(get_u32(f, 2)), max1);
    }
  }
  EXPECT_EQ(rpdos, 1500);
  EXPECT_GT(rig.ws.gate.clamped, 0u);
  EXPECT_EQ(rig.arm->node(0).counters().refused_targets, 0u);
  EXPECT_NEAR(rig.measured()[0], 2.9, 1e-3);
}

TEST(MasterFaults, DriveRefusesAnOutOfLimitTargetWithEmcy) {
  LoopbackRig rig;
  ASSERT_TRUE(rig.up().ok);
  const JointArray request = hold_at(rig);
  rig.cycle(request);
  const std::int32_t before = rig.arm->node(1).target_counts();
  // Someone else puts a target beyond the drive's 0x607D limits on the bus, then a SYNC.
  CanFrame rpdo = make_frame(canopen::rpdo1_id(2), {0x0F, 0x00, 0, 0, 0, 0});
  put_u32(rpdo, 2, 400000);
  ASSERT_TRUE(rig.spy().send(rpdo).is_ok());
  ASSERT_TRUE(rig.spy().send(make_frame(canopen::kSync, {1})).is_ok());
  rig.step_arm(rig.now);
  EXPECT_EQ(rig.arm->node(1).target_counts(), before);
  EXPECT_EQ(rig.arm->node(1).counters().refused_targets, 1u);
  EXPECT_TRUE(rig.arm->node(1).statusword() & cia402::kStatusInternalLimit);
  EXPECT_TRUE(rig.cycle(request).safe_stop);  // the master got the EMCY
  EXPECT_EQ(rig.ws.safe_stop, SafeStopReason::kEmergency);
  EXPECT_EQ(rig.ws.safe_stop_code, canopen::kEmcyReferenceLimit);
  EXPECT_EQ(rig.ws.safe_stop_node, 2);
}

TEST(MasterFaults, FollowingErrorFaultsTheDrive) {
  ArmModel sluggish;
  ASSERT_EQ(arm_model_by_name("sluggish", 1, 6, sluggish), "");
  LoopbackRig rig(&sluggish);
  ASSERT_TRUE(rig.up().ok);
  JointArray request = hold_at(rig);
  request[4] += 1.0;
  int k = 0;
  while (!rig.cycle(request).safe_stop && k < 1000) ++k;
  EXPECT_LT(k, 1000);
  EXPECT_EQ(rig.ws.safe_stop, SafeStopReason::kEmergency);
  EXPECT_EQ(rig.ws.safe_stop_code, canopen::kEmcyFollowingError);
  EXPECT_EQ(rig.ws.safe_stop_node, 5);
  EXPECT_EQ(rig.arm->node(4).state(), cia402::DriveState::kFault);
  EXPECT_TRUE(rig.arm->node(4).statusword() & cia402::kStatusFollowingError);
  // Recovery goes through fault reset (0x80) in the bring-up sequence.
  const BringUpResult again = rig.up();
  ASSERT_TRUE(again.ok) << again.error;
  bool fault_reset = false;
  for (const std::string& line : again.log) fault_reset = fault_reset || line.find("node 5: controlword 0x0080") == 0;
  EXPECT_TRUE(fault_reset);
}

TEST(MasterFaults, DriveQuickStopsWhenTheMasterHeartbeatStops) {
  LoopbackRig rig;
  ASSERT_TRUE(rig.up().ok);
  const JointArray request = hold_at(rig);
  for (int k = 0; k < 30; ++k) rig.cycle(request);
  // The master goes silent; the arm keeps running.
  std::int64_t t = rig.now;
  for (int k = 0; k < 200; ++k) {
    t += 4'000'000;
    rig.step_arm(t);
  }
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(rig.arm->node(j).state(), cia402::DriveState::kQuickStopActive);
    EXPECT_EQ(rig.arm->node(j).counters().heartbeat_timeouts, 1u);
  }
  int emcy = 0;
  for (const CanFrame& f : rig.seen) {
    if ((f.id & 0x780) == 0x080 && f.id != 0x080 && get_u16(f, 0) == canopen::kEmcyHeartbeat) ++emcy;
  }
  EXPECT_EQ(emcy, 6);
}

}  // namespace
