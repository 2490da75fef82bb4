#include <gtest/gtest.h>

#include <cmath>

#include "base/heap_guard.hpp"
#include "hal/canopen/cob_id.hpp"
#include "hal/cia402/drive_state.hpp"
#include "loopback_rig.hpp"

namespace {

using namespace arkin::hal;
using arkin::hal::testing::LoopbackRig;

TEST(MasterBringUp, NmtSdoMappingAndCia402SequenceEnableEveryDrive) {
  LoopbackRig rig;
  const BringUpResult r = rig.up();
  ASSERT_TRUE(r.ok) << r.error;
  for (std::size_t j = 0; j < rig.arm->nodes(); ++j) {
    EXPECT_EQ(rig.arm->node(j).nmt(), canopen::NmtState::kOperational);
    EXPECT_EQ(rig.arm->node(j).state(), cia402::DriveState::kOperationEnabled);
  }
  // The observer saw: NMT reset communication first, the mapping written by SDO, NMT start, and per drive the
  // controlwords 0x06, 0x07, 0x0F in that order, each followed by a statusword read-back.
  ASSERT_FALSE(rig.seen.empty());
  EXPECT_EQ(rig.seen.front().id, canopen::kNmt);
  EXPECT_EQ(rig.seen.front().data[0], 0x82);
  bool mapped_target = false, started = false;
  std::vector<std::uint16_t> controlwords_node3;
  for (std::size_t i = 0; i < rig.seen.size(); ++i) {
    const CanFrame& f = rig.seen[i];
    if (f.id == canopen::sdo_rx_id(4) && f.data[0] == 0x23 && get_u16(f, 1) == 0x1600 && f.data[3] == 2) {
      mapped_target = get_u32(f, 4) == 0x607A0020u;
    }
    if (f.id == canopen::kNmt && f.data[0] == 0x01) started = true;
    if (f.id == canopen::sdo_rx_id(3) && f.data[0] == 0x2B && get_u16(f, 1) == 0x6040) {
      EXPECT_TRUE(started) << "CiA 402 steps come after NMT start";
      controlwords_node3.push_back(get_u16(f, 4));
      // Next request to node 3 is the statusword read-back.
      for (std::size_t k = i + 1; k < rig.seen.size(); ++k) {
        if (rig.seen[k].id == canopen::sdo_rx_id(3)) {
          EXPECT_EQ(rig.seen[k].data[0], 0x40);
          EXPECT_EQ(get_u16(rig.seen[k], 1), 0x6041);
          break;
        }
      }
    }
  }
  EXPECT_TRUE(mapped_target);
  EXPECT_EQ(controlwords_node3, (std::vector<std::uint16_t>{0x06, 0x07, 0x0F}));
  // The gate starts where the joints stand (joint j starts at j*1000 counts).
  EXPECT_NEAR(rig.ws.gate.position[3], 3000.0 / 100000.0, 1e-4);
  EXPECT_NEAR(rig.ws.gate.position[1], -1000.0 / 100000.0, 1e-4);  // joint 2 mounted reversed
}

TEST(MasterBringUp, MissingNodeIsNamed) {
  LoopbackRig rig;
  rig.config = default_bus_config(1, 7, LoopbackRig::kPeriod);
  rig.config.boot_timeout_ns = 100'000'000;
  const BringUpResult r = rig.up();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("node(s): 7"), std::string::npos) << r.error;
}

TEST(MasterBringUp, SdoAbortCodeIsReported) {
  LoopbackRig rig;
  ASSERT_TRUE(rig.up().ok);
  SteppedWaiter waiter(rig.now, 1'000'000, [&](std::int64_t t) { rig.step_arm(t); });
  SdoClient sdo(rig.config, rig.ws, rig.master(), waiter);
  std::uint32_t v = 0;
  const std::string e = sdo.upload(2, {0x2000, 0}, v);
  EXPECT_NE(e.find("aborted 0x06020000"), std::string::npos) << e;
  EXPECT_EQ(sdo.last_abort(), canopen::kAbortNoObject);
  EXPECT_NE(sdo.download(2, {0x6041, 0}, 0, 2).find("0x06010002"), std::string::npos);  // read-only
  EXPECT_NE(sdo.download(2, {0x6060, 0}, 1, 1).find("0x06090030"), std::string::npos);  // only CSP
  EXPECT_EQ(sdo.upload(2, {0x1018, 1}, v), "");
  EXPECT_EQ(v, rig.model.vendor_id);
  rig.arm_alive = false;
  const std::string timeout = sdo.upload(2, {0x1018, 1}, v);
  EXPECT_NE(timeout.find("no SDO reply"), std::string::npos) << timeout;
  EXPECT_EQ(sdo.last_abort(), canopen::kAbortTimeout);
}

TEST(MasterStreaming, RpdoCarriesGatedTargetsSyncCountsAndTpdosAllArrive) {
  LoopbackRig rig;
  ASSERT_TRUE(rig.up().ok);
  rig.seen.clear();
  JointArray request{};
  for (int k = 0; k < 750; ++k) {
    const double t = k * 0.004;
    for (std::size_t j = 0; j < 6; ++j) request[j] = 0.4 * std::sin(0.8 * t + static_cast<double>(j));
    const CycleResult r = rig.cycle(request);
    ASSERT_FALSE(r.safe_stop) << to_string(rig.ws.safe_stop);
    ASSERT_TRUE(r.status.is_ok());
    // Each drive's latched target is the count value of the gated target of the previous SYNC's RPDO.
    for (std::size_t j = 0; j < 6; ++j) {
      ASSERT_EQ(rig.arm->node(j).target_counts(), cia402::to_counts(rig.config.drives[j].scaling, rig.ws.gated[j]));
    }
  }
  for (int k = 0; k < 100; ++k) rig.cycle(request);  // settle at the last target
  EXPECT_EQ(rig.ws.counters.tpdo_late, 0u);
  rig.drain();
  EXPECT_EQ(tpdo_lost(rig.config, rig.ws), 0u);
  EXPECT_EQ(rig.ws.counters.malformed, 0u);
  EXPECT_EQ(rig.ws.counters.unexpected, 0u);
  EXPECT_EQ(rig.ws.counters.sync_sent, 850u);
  // SYNC counter continuity as the observer saw it.
  int last = -1, syncs = 0;
  for (const CanFrame& f : rig.seen) {
    if (f.id != canopen::kSync) continue;
    ++syncs;
    if (last >= 0) {
      EXPECT_EQ(f.data[0], canopen::next_sync_counter(static_cast<std::uint8_t>(last), 240));
    }
    last = f.data[0];
  }
  EXPECT_EQ(syncs, 850);
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(rig.arm->node(j).counters().sync_gaps, 0u);
    EXPECT_EQ(rig.arm->node(j).counters().syncs, 850u);
  }
  const JointArray q = rig.measured();
  for (std::size_t j = 0; j < 6; ++j) EXPECT_NEAR(q[j], request[j], 2e-4) << "joint " << j;
}

TEST(MasterStreaming, CycleWithArmDoesNotAllocate) {
  ASSERT_TRUE(arkin::heap_guard::active());
  LoopbackRig rig;
  ASSERT_TRUE(rig.up().ok);
  JointArray request{};
  request[0] = 0.5;
  for (int k = 0; k < 10; ++k) rig.cycle(request);
  std::uint64_t allocations = 0;
  {
    arkin::heap_guard::Scope guard;
    for (int k = 0; k < 1000; ++k) {
      rig.now += LoopbackRig::kPeriod;
      (void)run_can_cycle(rig.config, rig.ws, rig.master(), request, rig.now, rig.now);
      rig.arm->step(rig.now);
    }
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(rig.ws.counters.tpdo_late, 0u);
  rig.drain();
  EXPECT_EQ(tpdo_lost(rig.config, rig.ws), 0u);
  EXPECT_NEAR(rig.measured()[0], 0.5, 1e-3);
}

}  // namespace
