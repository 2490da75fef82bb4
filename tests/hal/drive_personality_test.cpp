// arkin-arm personalities (apply_profiles), each on one drive driven frame by frame on simulated time:
// what a master sees from a drive with slow transitions, a late mode display, a fixed mapping, no boot-up,
// a minimal object dictionary, or lost TPDOs.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "drive_rig.hpp"
#include "hal/cia402/drive_state.hpp"

namespace {

using namespace arkin::hal;
using arkin::hal::testing::DriveRig;
using canopen::NmtCommand;
using cia402::DriveState;

constexpr int kNode = 1;

ArmModel with_profiles(const std::string& spec, std::size_t nodes = 1) {
  ArmModel m = default_arm_model(kNode, nodes);
  const std::string e = apply_profiles(spec, m);
  EXPECT_EQ(e, "");
  return m;
}

DriveState state_seen(DriveRig& rig) {
  return cia402::decode_statusword(static_cast<std::uint16_t>(rig.read_value(kNode, {0x6041, 0})));
}

TEST(DrivePersonality, UnknownNamesAndNodesAreNamed) {
  ArmModel m = default_arm_model(1, 6);
  std::string e = apply_profiles("slow-transitions,fast-food", m);
  EXPECT_NE(e.find("unknown personality 'fast-food'"), std::string::npos) << e;
  EXPECT_NE(e.find("lossy-tpdo"), std::string::npos) << "lists the known ones: " << e;
  EXPECT_EQ(m.drives[0].personality.transition_ns, 0) << "nothing applied on error";
  e = apply_profiles("5-8=no-bootup", m);
  EXPECT_NE(e.find("node 7"), std::string::npos) << e;
  EXPECT_NE(apply_profiles("x=no-bootup", m).find("--nodes"), std::string::npos);
  EXPECT_NE(apply_profiles("", m), "");
  // A subset, and personalities that combine.
  ASSERT_EQ(apply_profiles("4-6=fixed-mapping,no-bootup", m), "");
  ASSERT_EQ(apply_profiles("lossy-tpdo", m), "");
  EXPECT_TRUE(m.drives[2].personality.send_bootup);
  EXPECT_FALSE(m.drives[3].personality.send_bootup);
  EXPECT_EQ(m.drives[5].personality.fixed_mapping, DrivePersonality::FixedMapping::kMasters);
  EXPECT_EQ(m.drives[0].personality.fixed_mapping, DrivePersonality::FixedMapping::kNone);
  for (std::size_t j = 0; j < 6; ++j) EXPECT_EQ(m.drives[j].personality.drop_every_nth_tpdo, 50u);
}

TEST(DrivePersonality, SlowTransitionsShowTheOldStateUntilDoneAndLatchTheNextCommand) {
  DriveRig rig(with_profiles("slow-transitions"));
  rig.nmt(NmtCommand::kStart);
  ASSERT_EQ(rig.write(kNode, {0x6040, 0}, 0x06, 2), 0u);
  rig.advance(10'000'000);
  EXPECT_EQ(state_seen(rig), DriveState::kSwitchOnDisabled) << "10 ms after shutdown";
  rig.advance(10'000'000);
  EXPECT_EQ(state_seen(rig), DriveState::kReadyToSwitchOn) << "20 ms after";
  // Shutdown then switch on at once: the second is latched and runs after the first.
  ASSERT_EQ(rig.write(kNode, {0x6040, 0}, 0x00, 2), 0u);
  rig.advance(20'000'000);
  ASSERT_EQ(state_seen(rig), DriveState::kSwitchOnDisabled);
  ASSERT_EQ(rig.write(kNode, {0x6040, 0}, 0x06, 2), 0u);
  ASSERT_EQ(rig.write(kNode, {0x6040, 0}, 0x07, 2), 0u);
  rig.advance(20'000'000);
  EXPECT_EQ(state_seen(rig), DriveState::kReadyToSwitchOn);
  rig.advance(20'000'000);
  EXPECT_EQ(state_seen(rig), DriveState::kSwitchedOn);
  // The first enable after power-on searches commutation: 100 ms.
  ASSERT_EQ(rig.write(kNode, {0x6040, 0}, 0x0F, 2), 0u);
  rig.advance(50'000'000);
  EXPECT_EQ(state_seen(rig), DriveState::kSwitchedOn) << "50 ms into the commutation search";
  rig.advance(50'000'000);
  EXPECT_EQ(state_seen(rig), DriveState::kOperationEnabled);
  // Later enables take the ordinary 20 ms.
  ASSERT_EQ(rig.write(kNode, {0x6040, 0}, 0x07, 2), 0u);
  rig.advance(20'000'000);
  ASSERT_EQ(state_seen(rig), DriveState::kSwitchedOn);
  ASSERT_EQ(rig.write(kNode, {0x6040, 0}, 0x0F, 2), 0u);
  rig.advance(10'000'000);
  EXPECT_EQ(state_seen(rig), DriveState::kSwitchedOn);
  rig.advance(10'000'000);
  EXPECT_EQ(state_seen(rig), DriveState::kOperationEnabled);
}

TEST(DrivePersonality, LateModeDisplayFollows6060After20Ms) {
  DriveRig rig(with_profiles("late-mode-display"));
  ASSERT_EQ(rig.write(kNode, {0x6060, 0}, 8, 1), 0u);
  EXPECT_EQ(rig.read_value(kNode, {0x6061, 0}), 0u) << "at once";
  rig.advance(10'000'000);
  EXPECT_EQ(rig.read_value(kNode, {0x6061, 0}), 0u) << "after 10 ms";
  rig.advance(10'000'000);
  EXPECT_EQ(rig.read_value(kNode, {0x6061, 0}), 8u) << "after 20 ms";
  DriveRig ideal;
  ASSERT_EQ(ideal.write(kNode, {0x6060, 0}, 8, 1), 0u);
  EXPECT_EQ(ideal.read_value(kNode, {0x6061, 0}), 8u) << "the default drive shows it at once";
}

TEST(DrivePersonality, FixedMappingRefusesWritesAndStreamsFromPowerOn) {
  DriveRig rig(with_profiles("fixed-mapping"));
  EXPECT_EQ(rig.read_value(kNode, {0x1600, 0}), 2u);
  EXPECT_EQ(rig.read_value(kNode, {0x1600, 1}), 0x60400010u);
  EXPECT_EQ(rig.read_value(kNode, {0x1600, 2}), 0x607A0020u);
  EXPECT_EQ(rig.read_value(kNode, {0x1A00, 0}), 2u);
  EXPECT_EQ(rig.read_value(kNode, {0x1A00, 1}), 0x60410010u);
  EXPECT_EQ(rig.read_value(kNode, {0x1A00, 2}), 0x60640020u);
  EXPECT_EQ(rig.read_value(kNode, {0x1400, 1}), canopen::rpdo1_id(kNode)) << "valid from power-on";
  EXPECT_EQ(rig.read_value(kNode, {0x1800, 1}), canopen::tpdo1_id(kNode));
  for (std::uint16_t index : {0x1600, 0x1A00}) {
    for (std::uint8_t sub = 0; sub <= 4; ++sub) {
      EXPECT_EQ(rig.write(kNode, {index, sub}, sub == 0 ? 0 : 0x60410010, sub == 0 ? 1 : 4), canopen::kAbortReadOnly)
          << std::hex << index << ":" << int{sub};
    }
  }
  EXPECT_EQ(rig.write(kNode, {0x1400, 1}, 0x80000000u | canopen::rpdo1_id(kNode), 4), canopen::kAbortReadOnly);
  EXPECT_EQ(rig.write(kNode, {0x1800, 1}, 0x80000000u | canopen::tpdo1_id(kNode), 4), canopen::kAbortReadOnly);
  // No mapping written: NMT start and SYNC give TPDO1 = statusword + position, and RPDO1 is obeyed.
  rig.nmt(NmtCommand::kStart);
  const std::size_t before = rig.sent.size();
  rig.sync();
  std::vector<CanFrame> tpdo = rig.frames(canopen::tpdo1_id(kNode), before);
  ASSERT_EQ(tpdo.size(), 1u);
  ASSERT_EQ(tpdo[0].len, 6);
  EXPECT_EQ(cia402::decode_statusword(get_u16(tpdo[0], 0)), DriveState::kSwitchOnDisabled);
  CanFrame rpdo = make_frame(canopen::rpdo1_id(kNode), {0x06, 0x00, 0, 0, 0, 0});
  rig.send(rpdo);
  rig.sync();
  tpdo = rig.frames(canopen::tpdo1_id(kNode), before);
  ASSERT_EQ(tpdo.size(), 2u);
  EXPECT_EQ(cia402::decode_statusword(get_u16(tpdo[1], 0)), DriveState::kReadyToSwitchOn);
  // Reset communication keeps the firmware's mapping.
  rig.nmt(NmtCommand::kResetCommunication);
  EXPECT_EQ(rig.read_value(kNode, {0x1A00, 0}), 2u);
  EXPECT_EQ(rig.read_value(kNode, {0x1800, 1}), canopen::tpdo1_id(kNode));
}

TEST(DrivePersonality, FixedMappingOtherSendsVelocityInsteadOfPosition) {
  ArmModel m = with_profiles("fixed-mapping-other");
  m.drives[0].initial_counts = 12345;
  DriveRig rig(m);
  EXPECT_EQ(rig.read_value(kNode, {0x1A00, 2}), 0x606C0020u);
  EXPECT_EQ(rig.write(kNode, {0x1A00, 0}, 0, 1), canopen::kAbortReadOnly);
  rig.nmt(NmtCommand::kStart);
  const std::size_t before = rig.sent.size();
  rig.sync();
  const std::vector<CanFrame> tpdo = rig.frames(canopen::tpdo1_id(kNode), before);
  ASSERT_EQ(tpdo.size(), 1u);
  ASSERT_EQ(tpdo[0].len, 6) << "the same length as the master's mapping: only reading 0x1A00 tells";
  EXPECT_EQ(get_u32(tpdo[0], 2), 0u) << "velocity at rest, not the position 12345";
}

TEST(DrivePersonality, NoBootupStillAnswersSdoAndHeartbeatsOnce1017IsWritten) {
  DriveRig rig(with_profiles("no-bootup"));
  rig.advance(100'000'000);
  rig.nmt(NmtCommand::kResetCommunication);
  rig.advance(10'000'000);
  rig.nmt(NmtCommand::kResetNode);
  rig.advance(10'000'000);
  EXPECT_EQ(rig.frames(canopen::heartbeat_id(kNode)).size(), 0u) << "no boot-up, ever";
  EXPECT_EQ(rig.node().nmt(), canopen::NmtState::kPreOperational);
  EXPECT_EQ(rig.read_value(kNode, {0x1000, 0}), 0x00020192u);
  ASSERT_EQ(rig.write(kNode, {0x1017, 0}, 50, 2), 0u);
  rig.advance(200'000'000);
  const std::vector<CanFrame> hb = rig.frames(canopen::heartbeat_id(kNode));
  ASSERT_GE(hb.size(), 4u);
  for (const CanFrame& f : hb) EXPECT_EQ(f.data[0], 0x7F);
  DriveRig ideal;
  ASSERT_EQ(ideal.frames(canopen::heartbeat_id(kNode)).size(), 1u) << "the default drive boots up";
}

TEST(DrivePersonality, MinimalOdLacksTheOptionalObjectsAndStillFollowsTargets) {
  DriveRig rig(with_profiles("minimal-od"));
  std::uint32_t v = 0;
  for (std::uint16_t index : {0x60C2, 0x1016, 0x1008, 0x1009, 0x100A, 0x6502}) {
    EXPECT_EQ(rig.read(kNode, {index, 0}, v), canopen::kAbortNoObject) << std::hex << index;
  }
  EXPECT_EQ(rig.read(kNode, {0x1016, 1}, v), canopen::kAbortNoObject);
  EXPECT_EQ(rig.read(kNode, {0x1018, 2}, v), canopen::kAbortNoSubIndex);
  EXPECT_EQ(rig.read_value(kNode, {0x1018, 0}), 1u);
  EXPECT_EQ(rig.read_value(kNode, {0x1018, 1}), rig.model.vendor_id);
  EXPECT_EQ(rig.write(kNode, {0x1016, 1}, 0x007F01F4, 4), canopen::kAbortNoObject);
  // Without 0x60C2 the drive interpolates over the SYNC period it measures: it moves as the default drive
  // does with 0x60C2 = 4 ms.
  DriveRig ideal;
  for (DriveRig* r : {&rig, &ideal}) {
    r->nmt(NmtCommand::kStart);
    for (std::uint16_t cw : {0x06, 0x07, 0x0F}) ASSERT_EQ(r->write(kNode, {0x6040, 0}, cw, 2), 0u);
    ASSERT_EQ(r->write(kNode, {0x607A, 0}, 2000, 4), 0u);
    for (int k = 0; k < 100; ++k) {
      r->advance(4'000'000);
      r->sync();
    }
    EXPECT_EQ(r->node().state(), DriveState::kOperationEnabled);
  }
  EXPECT_NEAR(rig.node().position_counts(), 2000, 5);
  EXPECT_EQ(rig.node().position_counts(), ideal.node().position_counts());
}

TEST(DrivePersonality, LossyTpdoDropsEveryFiftieth) {
  DriveRig rig(with_profiles("lossy-tpdo"));
  ASSERT_EQ(rig.write(kNode, {0x1A00, 0}, 0, 1), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1A00, 1}, 0x60410010, 4), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1A00, 0}, 1, 1), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1800, 2}, 1, 1), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1800, 1}, canopen::tpdo1_id(kNode), 4), 0u);
  rig.nmt(NmtCommand::kStart);
  std::vector<int> missing;
  for (int k = 1; k <= 200; ++k) {
    const std::size_t before = rig.sent.size();
    rig.sync();
    if (rig.frames(canopen::tpdo1_id(kNode), before).empty()) missing.push_back(k);
  }
  EXPECT_EQ(missing, (std::vector<int>{50, 100, 150, 200}));
  EXPECT_EQ(rig.node().counters().tpdos_dropped, 4u);
}

}  // namespace
