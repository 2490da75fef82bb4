// The master against drives that behave as real ones do (arkin-arm personalities, virtual_arm/arm_model.hpp):
// slow CiA 402 transitions, a late 0x6061, fixed PDO mappings, no boot-up message, a minimal object dictionary,
// lost TPDOs, and all of them on one bus. Each brings up and streams, or fails clearly; every one ends with
// no drive in operation enabled.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "hal/canopen/cob_id.hpp"
#include "hal/cia402/drive_state.hpp"
#include "hal/master/drive_file.hpp"
#include "hal/stream/stream_session.hpp"
#include "hal/virtual_arm/drive_eds.hpp"
#include "loopback_rig.hpp"

namespace {

using namespace arkin::hal;
using arkin::hal::testing::LoopbackRig;

ArmModel arm_with(const std::string& profiles) {
  ArmModel model = default_arm_model(1, 6);
  const std::string e = apply_profiles(profiles, model);
  EXPECT_EQ(e, "") << profiles;
  return model;
}

void expect_nothing_enabled(const LoopbackRig& rig) {
  for (std::size_t j = 0; j < rig.arm->nodes(); ++j) {
    EXPECT_NE(rig.arm->node(j).state(), cia402::DriveState::kOperationEnabled) << "node " << rig.arm->node(j).id();
    EXPECT_NE(rig.arm->node(j).nmt(), canopen::NmtState::kOperational) << "node " << rig.arm->node(j).id();
  }
}

// A session of `cycles` SYNCs on simulated time, then the safe end.
StreamReport stream(LoopbackRig& rig, std::int64_t cycles) {
  StreamOptions options;
  options.simulated_time = true;
  options.hold_cycles = cycles;
  return run_stream(rig.config, rig.master(), nullptr, options, [&](std::int64_t t) { rig.step_arm(t); });
}

std::size_t sdo_aborts(const LoopbackRig& rig) {
  return static_cast<std::size_t>(std::count_if(rig.seen.begin(), rig.seen.end(), [](const CanFrame& f) {
    return (f.id & 0x780) == canopen::kSdoTxBase && f.data[0] == 0x80;
  }));
}

std::size_t writes_to(const LoopbackRig& rig, std::uint16_t index) {
  return static_cast<std::size_t>(std::count_if(rig.seen.begin(), rig.seen.end(), [&](const CanFrame& f) {
    return (f.id & 0x780) == canopen::kSdoRxBase && (f.data[0] & 0xE0) == 0x20 && get_u16(f, 1) == index;
  }));
}

TEST(MasterPersonalities, SlowTransitionsArePolledNotRepeated) {
  ArmModel model = arm_with("slow-transitions");
  LoopbackRig rig(&model);
  const StreamReport r = stream(rig, 50);
  ASSERT_TRUE(r.ok()) << format_report(r);
  // Each drive: 100 ms to the first enable (commutation) and 20 ms per other transition, each written once.
  for (const NodeBringUpTime& t : r.bring_up.timing) EXPECT_GE(t.enable_ns, 140'000'000) << "node " << t.node;
  EXPECT_EQ(writes_to(rig, 0x6040), 4u * 6u) << "one controlword write per transition: 3 up, 1 down";
  expect_nothing_enabled(rig);
}

TEST(MasterPersonalities, ADriveTooSlowForTheDeadlineFailsAndNothingStaysEnabled) {
  // Node 6 of 6 is slower than the deadline: nodes 1..5 were enabled by then.
  ArmModel model = arm_with("6=slow-transitions");
  LoopbackRig rig(&model);
  rig.config.transition_timeout_ns = 50'000'000;
  const BringUpResult r = rig.up();
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("node 6: still"), std::string::npos) << r.error;
  EXPECT_EQ(r.shut_down.log.size(), 6u);
  EXPECT_TRUE(r.shut_down.ok);
  expect_nothing_enabled(rig);
}

TEST(MasterPersonalities, LateModeDisplayIsPolled) {
  ArmModel model = arm_with("late-mode-display");
  LoopbackRig rig(&model);
  const StreamReport r = stream(rig, 50);
  ASSERT_TRUE(r.ok()) << format_report(r);
  for (const NodeBringUpTime& t : r.bring_up.timing) EXPECT_GE(t.configure_ns, 20'000'000) << "node " << t.node;
}

TEST(MasterPersonalities, AFixedMappingThatMatchesIsReadNotWritten) {
  ArmModel model = arm_with("fixed-mapping");
  LoopbackRig rig(&model);
  const StreamReport r = stream(rig, 50);
  ASSERT_TRUE(r.ok()) << format_report(r);
  EXPECT_EQ(writes_to(rig, 0x1600), 0u);
  EXPECT_EQ(writes_to(rig, 0x1A00), 0u);
  EXPECT_EQ(r.tpdo_lost, 0u);
}

TEST(MasterPersonalities, AFixedMappingThatDiffersIsAClearError) {
  ArmModel model = arm_with("3=fixed-mapping-other");
  LoopbackRig rig(&model);
  const BringUpResult r = rig.up();
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("node 3: TPDO1 mapping 0x1A00 is fixed (read-only) and maps 0x60410010 0x606C0020"),
            std::string::npos)
      << r.error;
  EXPECT_NE(r.error.find("arkin needs 0x60410010 0x60640020"), std::string::npos) << r.error;
  expect_nothing_enabled(rig);
}

TEST(MasterPersonalities, ADriveWithoutBootUpIsFoundBySdo) {
  ArmModel model = arm_with("2,5=no-bootup");
  LoopbackRig rig(&model);
  const StreamReport r = stream(rig, 50);
  ASSERT_TRUE(r.ok()) << format_report(r);
  std::size_t warned = 0;
  for (const std::string& w : r.bring_up.warnings) warned += w.find("no boot-up message") != std::string::npos;
  EXPECT_EQ(warned, 2u);
}

TEST(MasterPersonalities, ADriveWithoutBootUpButWithHeartbeatsIsFoundByThem) {
  ArmModel model = arm_with("2=no-bootup");
  LoopbackRig rig(&model);
  bool sent = false;
  SteppedWaiter waiter(rig.now, 1'000'000, [&](std::int64_t t) {
    if (!sent) sent = static_cast<bool>(rig.spy().send(make_frame(canopen::heartbeat_id(2), {0x7F})));
    rig.step_arm(t);
  });
  const BringUpResult r = bring_up(rig.config, rig.ws, rig.master(), waiter);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0], "node 2: no boot-up message; found by its heartbeat");
}

TEST(MasterPersonalities, AMinimalDictionaryIsProbedOrKnownFromItsEds) {
  ArmModel model = arm_with("minimal-od");
  {
    LoopbackRig rig(&model);
    const StreamReport r = stream(rig, 50);
    ASSERT_TRUE(r.ok()) << format_report(r);
    EXPECT_GT(sdo_aborts(rig), 0u) << "without an EDS the absent objects are asked for";
    const std::string all = [&] {
      std::string s;
      for (const std::string& w : r.bring_up.warnings) s += w + "\n";
      return s;
    }();
    EXPECT_NE(all.find("no heartbeat consumer (0x1016)"), std::string::npos) << all;
    EXPECT_NE(all.find("no interpolation period (0x60C2)"), std::string::npos) << all;
    expect_nothing_enabled(rig);
  }
  // With the drive's EDS the master knows beforehand: not one SDO abort.
  const std::string path = ::testing::TempDir() + "minimal_od.eds";
  std::ofstream(path) << write_drive_eds(model.drives[0], model, "minimal_od.eds");
  DriveSetup setup = demo_drive_setup({1, 2, 3, 4, 5, 6}, LoopbackRig::kPeriod);
  for (std::size_t j = 0; j < 6; ++j) setup.eds[j] = path;
  ASSERT_EQ(finish_drive_setup(setup, nullptr), "");
  EXPECT_TRUE(setup.bus.drives[0].objects.from_eds);
  EXPECT_FALSE(setup.bus.drives[0].objects.consumer_heartbeat);
  LoopbackRig rig(&model);
  rig.config = setup.bus;
  const StreamReport r = stream(rig, 50);
  ASSERT_TRUE(r.ok()) << format_report(r);
  EXPECT_EQ(sdo_aborts(rig), 0u);
}

TEST(MasterPersonalities, LostTpdosAreCountedNotFatal) {
  ArmModel model = arm_with("lossy-tpdo");
  LoopbackRig rig(&model);
  const StreamReport r = stream(rig, 500);
  ASSERT_TRUE(r.ok()) << format_report(r);
  EXPECT_GE(r.tpdo_lost, 6u * 9u);  // one in 50 of 500 per drive
  EXPECT_LE(r.tpdo_lost, 6u * 11u);
}

TEST(MasterPersonalities, AMixedBusBringsUpStreamsAndEndsSafely) {
  ArmModel model = default_arm_model(1, 6);
  for (const char* spec : {"1=slow-transitions", "2=late-mode-display", "3=fixed-mapping", "4=no-bootup",
                           "5=minimal-od", "6=lossy-tpdo,slow-transitions"}) {
    ASSERT_EQ(apply_profiles(spec, model), "") << spec;
  }
  LoopbackRig rig(&model);
  const StreamReport r = stream(rig, 300);
  ASSERT_TRUE(r.ok()) << format_report(r);
  EXPECT_TRUE(r.shut_down.ok);
  expect_nothing_enabled(rig);
}

}  // namespace
