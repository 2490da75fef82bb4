// The virtual drive as a standard CiA 301 / CiA 402 slave, driven frame by frame on the loopback bus:
// 0x6502, EMCY 0x0000 when an error clears, TPDO transmission types (every n-th SYNC, acyclic synchronous,
// event-driven with inhibit time and event timer), and segmented SDO (strings of any size, toggle, timeout).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "base/heap_guard.hpp"
#include "drive_rig.hpp"
#include "hal/cia402/drive_state.hpp"

namespace {

using namespace arkin::hal;
using arkin::hal::testing::DriveRig;
using canopen::NmtCommand;

constexpr int kNode = 1;

ArmModel quiet_arm() {  // no encoder noise: the mapped data changes only when the drive does something
  ArmModel m = default_arm_model(kNode, 1);
  m.drives[0].noise_counts = 0;
  return m;
}

void enable(DriveRig& rig) {
  rig.nmt(NmtCommand::kStart);
  for (std::uint16_t cw : {0x06, 0x07, 0x0F}) ASSERT_EQ(rig.write(kNode, {0x6040, 0}, cw, 2), 0u);
  ASSERT_EQ(rig.node().state(), cia402::DriveState::kOperationEnabled);
}

// TPDO1 = statusword + position actual, transmission `type`, enabled (the master's mapping).
void map_tpdo(DriveRig& rig, std::uint8_t type, std::uint16_t inhibit_100us = 0, std::uint16_t event_ms = 0) {
  ASSERT_EQ(rig.write(kNode, {0x1A00, 0}, 0, 1), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1A00, 1}, 0x60410010, 4), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1A00, 2}, 0x60640020, 4), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1A00, 0}, 2, 1), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1800, 2}, type, 1), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1800, 3}, inhibit_100us, 2), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1800, 5}, event_ms, 2), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1800, 1}, canopen::tpdo1_id(kNode), 4), 0u);
}

std::size_t emcy_count(const DriveRig& rig, std::uint16_t code, std::size_t from = 0) {
  std::size_t n = 0;
  for (const CanFrame& f : rig.frames(canopen::emcy_id(kNode), from)) n += get_u16(f, 0) == code ? 1 : 0;
  return n;
}

void drive_into_following_error(DriveRig& rig) {
  enable(rig);
  ASSERT_EQ(rig.write(kNode, {0x607A, 0}, 250000, 4), 0u);  // far beyond what the motor reaches in 20 ms
  for (int k = 0; k < 40 && rig.node().state() != cia402::DriveState::kFault; ++k) {
    rig.advance(4'000'000);
    rig.sync();
  }
  ASSERT_EQ(rig.node().state(), cia402::DriveState::kFault);
  ASSERT_EQ(emcy_count(rig, canopen::kEmcyFollowingError), 1u);
}

TEST(DriveNode, SupportedDriveModesReportCspOnly) {
  DriveRig rig;
  std::uint32_t modes = 0;
  ASSERT_EQ(rig.read(kNode, {0x6502, 0}, modes), 0u);
  EXPECT_EQ(modes, 0x80u) << "bit 7 = cyclic synchronous position, nothing else";
  EXPECT_EQ(rig.write(kNode, {0x6502, 0}, 0xFF, 4), canopen::kAbortReadOnly);
  std::uint32_t velocity = 1;
  EXPECT_EQ(rig.read(kNode, {0x606C, 0}, velocity), 0u);
  EXPECT_EQ(velocity, 0u) << "a drive at rest";
}

TEST(DriveNode, FaultResetSendsEmcyNoErrorWithErrorRegisterZero) {
  DriveRig rig;
  drive_into_following_error(rig);
  EXPECT_NE(rig.read_value(kNode, {0x1001, 0}), 0u);
  const std::size_t before = rig.sent.size();
  ASSERT_EQ(rig.write(kNode, {0x6040, 0}, 0x80, 2), 0u);
  EXPECT_EQ(rig.node().state(), cia402::DriveState::kSwitchOnDisabled);
  const std::vector<CanFrame> emcy = rig.frames(canopen::emcy_id(kNode), before);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(get_u16(emcy[0], 0), canopen::kEmcyNoError);
  EXPECT_EQ(emcy[0].data[2], 0) << "error register";
  EXPECT_EQ(rig.read_value(kNode, {0x1001, 0}), 0u);
  EXPECT_EQ(rig.read_value(kNode, {0x603F, 0}), 0u);
  // A second fault-reset edge with no fault active says nothing more.
  ASSERT_EQ(rig.write(kNode, {0x6040, 0}, 0x00, 2), 0u);
  ASSERT_EQ(rig.write(kNode, {0x6040, 0}, 0x80, 2), 0u);
  EXPECT_EQ(emcy_count(rig, canopen::kEmcyNoError), 1u);
}

TEST(DriveNode, ResetNodeClearsAnActiveErrorWithEmcyNoErrorAfterTheBootUp) {
  DriveRig rig;
  drive_into_following_error(rig);
  const std::size_t before = rig.sent.size();
  rig.nmt(NmtCommand::kResetNode);
  rig.advance(1'000'000);
  ASSERT_GE(rig.sent.size(), before + 2);
  EXPECT_EQ(rig.sent[before].id, canopen::heartbeat_id(kNode));
  EXPECT_EQ(rig.sent[before].data[0], 0x00) << "boot-up first";
  EXPECT_EQ(rig.sent[before + 1].id, canopen::emcy_id(kNode));
  EXPECT_EQ(get_u16(rig.sent[before + 1], 0), canopen::kEmcyNoError);
  // Without an active error a reset node sends no EMCY.
  const std::size_t again = rig.sent.size();
  rig.nmt(NmtCommand::kResetNode);
  rig.advance(1'000'000);
  EXPECT_EQ(rig.frames(canopen::emcy_id(kNode), again).size(), 0u);
}

TEST(DriveNode, TransmissionTypeNSendsTpdoOnEveryNthSync) {
  DriveRig rig;
  map_tpdo(rig, 3);
  rig.nmt(NmtCommand::kStart);
  const std::size_t before = rig.sent.size();
  for (int k = 0; k < 9; ++k) {
    rig.advance(4'000'000);
    rig.sync();
    EXPECT_EQ(rig.frames(canopen::tpdo1_id(kNode), before).size(), static_cast<std::size_t>((k + 1) / 3));
  }
  // The master's type 1 is still every SYNC.
  ASSERT_EQ(rig.write(kNode, {0x1800, 2}, 1, 1), 0u);
  const std::size_t at = rig.sent.size();
  for (int k = 0; k < 5; ++k) rig.sync();
  EXPECT_EQ(rig.frames(canopen::tpdo1_id(kNode), at).size(), 5u);
}

TEST(DriveNode, AcyclicSynchronousTpdoGoesAtTheSyncAfterAChange) {
  DriveRig rig(quiet_arm());
  map_tpdo(rig, 0);
  enable(rig);
  rig.sync();  // first SYNC: nothing sent yet, so it goes
  const std::size_t settled = rig.sent.size();
  EXPECT_EQ(rig.frames(canopen::tpdo1_id(kNode)).size(), 1u);
  for (int k = 0; k < 5; ++k) rig.sync();  // at rest, nothing changes
  EXPECT_EQ(rig.frames(canopen::tpdo1_id(kNode), settled).size(), 0u);
  ASSERT_EQ(rig.write(kNode, {0x6040, 0}, 0x07, 2), 0u);  // statusword changes: switched on
  rig.advance(10'000'000);
  EXPECT_EQ(rig.frames(canopen::tpdo1_id(kNode), settled).size(), 0u) << "not before the SYNC";
  rig.sync();
  const std::vector<CanFrame> tpdo = rig.frames(canopen::tpdo1_id(kNode), settled);
  ASSERT_EQ(tpdo.size(), 1u);
  EXPECT_EQ(cia402::decode_statusword(get_u16(tpdo[0], 0)), cia402::DriveState::kSwitchedOn);
  rig.sync();
  EXPECT_EQ(rig.frames(canopen::tpdo1_id(kNode), settled).size(), 1u);
}

TEST(DriveNode, EventDrivenTpdoFollowsChangesNoFasterThanTheInhibitTime) {
  DriveRig rig(quiet_arm());
  map_tpdo(rig, 0xFF, 100);  // inhibit 10 ms
  rig.nmt(NmtCommand::kStart);
  EXPECT_EQ(rig.frames(canopen::tpdo1_id(kNode)).size(), 1u) << "the first one on entering operational";
  rig.advance(50'000'000);
  EXPECT_EQ(rig.frames(canopen::tpdo1_id(kNode)).size(), 1u) << "no change, no event timer: nothing";
  ASSERT_EQ(rig.write(kNode, {0x6040, 0}, 0x06, 2), 0u);
  rig.advance(1'000'000);
  ASSERT_EQ(rig.frames(canopen::tpdo1_id(kNode)).size(), 2u) << "a change goes out at once";
  const std::int64_t first = rig.now;
  ASSERT_EQ(rig.write(kNode, {0x6040, 0}, 0x07, 2), 0u);  // another change within the inhibit time
  rig.advance(first + 8'000'000 - rig.now);
  EXPECT_EQ(rig.frames(canopen::tpdo1_id(kNode)).size(), 2u) << "held back by the inhibit time";
  rig.advance(first + 10'000'000 - rig.now);
  const std::vector<CanFrame> tpdo = rig.frames(canopen::tpdo1_id(kNode));
  ASSERT_EQ(tpdo.size(), 3u);
  EXPECT_EQ(cia402::decode_statusword(get_u16(tpdo[2], 0)), cia402::DriveState::kSwitchedOn);
  EXPECT_EQ(rig.write(kNode, {0x1800, 3}, 10, 2), canopen::kAbortDeviceState) << "inhibit only while invalid";
}

TEST(DriveNode, EventTimerSendsTheTpdoWithoutAChange) {
  DriveRig rig(quiet_arm());
  map_tpdo(rig, 0xFE, 0, 50);
  rig.nmt(NmtCommand::kStart);
  rig.advance(500'000'000);
  const std::size_t n = rig.frames(canopen::tpdo1_id(kNode)).size();
  EXPECT_EQ(n, 11u) << "one on start, then every 50 ms";
}

TEST(DriveNode, ReservedTransmissionTypesAreRefusedTheOthersAccepted) {
  DriveRig rig;
  for (std::uint16_t index : {0x1400, 0x1800}) {
    for (std::uint32_t type : {0u, 1u, 2u, 240u, 0xFEu, 0xFFu}) {
      EXPECT_EQ(rig.write(kNode, {index, 2}, type, 1), 0u) << std::hex << index << " type " << type;
    }
    for (std::uint32_t type : {241u, 253u}) {
      EXPECT_EQ(rig.write(kNode, {index, 2}, type, 1), canopen::kAbortValueRange) << std::hex << index;
    }
  }
}

TEST(DriveNode, RpdoEventTimerReportsAMissingRpdoOnce) {
  DriveRig rig;
  ASSERT_EQ(rig.write(kNode, {0x1600, 0}, 0, 1), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1600, 1}, 0x60400010, 4), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1600, 0}, 1, 1), 0u);
  ASSERT_EQ(rig.write(kNode, {0x1400, 5}, 20, 2), 0u);  // 20 ms deadline
  ASSERT_EQ(rig.write(kNode, {0x1400, 1}, canopen::rpdo1_id(kNode), 4), 0u);
  rig.nmt(NmtCommand::kStart);
  rig.advance(100'000'000);
  EXPECT_EQ(emcy_count(rig, canopen::kEmcyRpdoTimeout), 0u) << "armed by the first RPDO only";
  for (int k = 0; k < 10; ++k) {
    rig.send(make_frame(canopen::rpdo1_id(kNode), {0x00, 0x00}));
    rig.advance(10'000'000);
  }
  EXPECT_EQ(emcy_count(rig, canopen::kEmcyRpdoTimeout), 0u) << "every 10 ms is within 20 ms";
  rig.advance(15'000'000);
  EXPECT_EQ(emcy_count(rig, canopen::kEmcyRpdoTimeout), 1u);
  rig.advance(100'000'000);
  EXPECT_EQ(emcy_count(rig, canopen::kEmcyRpdoTimeout), 1u) << "once per silence";
  EXPECT_EQ(rig.node().counters().rpdo_timeouts, 1u);
}

TEST(DriveNodeSdo, StringsUploadSegmented) {
  DriveRig rig;
  std::string text;
  ASSERT_EQ(rig.upload_text(kNode, {0x1008, 0}, text), 0u);
  EXPECT_EQ(text, "arkin-arm");
  ASSERT_EQ(rig.upload_text(kNode, {0x1009, 0}, text), 0u);
  EXPECT_FALSE(text.empty());
  ASSERT_EQ(rig.upload_text(kNode, {0x100A, 0}, text), 0u);
  EXPECT_NE(text.find("arkin-arm"), std::string::npos);
  // On the wire: initiate response with the size, then segments with toggles 0, 1.
  const std::size_t before = rig.sent.size();
  ASSERT_EQ(rig.upload_text(kNode, {0x1008, 0}, text), 0u);
  const std::vector<CanFrame> replies = rig.frames(canopen::sdo_tx_id(kNode), before);
  ASSERT_EQ(replies.size(), 3u);
  EXPECT_EQ(replies[0].data[0], 0x41);
  EXPECT_EQ(get_u32(replies[0], 4), 9u);
  EXPECT_EQ(replies[1].data[0], 0x00) << "toggle 0, 7 bytes, more to come";
  EXPECT_EQ(replies[2].data[0], 0x10 | ((7 - 2) << 1) | 1) << "toggle 1, 2 bytes, last";
  // A numeric object still answers expedited, exactly as before.
  std::vector<std::uint8_t> bytes;
  ASSERT_EQ(rig.upload_bytes(kNode, {0x1000, 0}, bytes), 0u);
  EXPECT_EQ(bytes, (std::vector<std::uint8_t>{0x92, 0x01, 0x02, 0x00}));
}

TEST(DriveNodeSdo, SegmentedDownloadWritesAStringObject) {
  DriveRig rig;
  const std::string label = "left shoulder, joint 2";
  ASSERT_EQ(rig.download_segmented(kNode, {0x2001, 0}, std::vector<std::uint8_t>(label.begin(), label.end())), 0u);
  std::string back;
  ASSERT_EQ(rig.upload_text(kNode, {0x2001, 0}, back), 0u);
  EXPECT_EQ(back, label);
  ASSERT_EQ(rig.write(kNode, {0x2001, 0}, 0x0000694A, 2), 0u);  // expedited "Ji"
  ASSERT_EQ(rig.upload_text(kNode, {0x2001, 0}, back), 0u);
  EXPECT_EQ(back, "Ji");
  // A numeric object may come segmented too.
  ASSERT_EQ(rig.download_segmented(kNode, {0x1017, 0}, {0x32, 0x00}), 0u);
  EXPECT_EQ(rig.read_value(kNode, {0x1017, 0}), 50u);
  EXPECT_EQ(rig.download_segmented(kNode, {0x1017, 0}, {0x32, 0x00, 0x00}), canopen::kAbortLengthTooHigh);
  EXPECT_EQ(rig.download_segmented(kNode, {0x2001, 0}, std::vector<std::uint8_t>(40, 'x')),
            canopen::kAbortLengthTooHigh);
  EXPECT_EQ(rig.download_segmented(kNode, {0x1008, 0}, {'x', 'y', 'z', 'w', 'v'}), canopen::kAbortReadOnly);
  EXPECT_EQ(rig.download_segmented(kNode, {0x2FFF, 0}, {1, 2, 3, 4, 5}), canopen::kAbortNoObject);
}

TEST(DriveNodeSdo, ToggleErrorAndIdleTransferAreAborted) {
  DriveRig rig;
  ASSERT_EQ(rig.request(canopen::sdo_upload_request(kNode, {0x1008, 0})).data[0], 0x41);
  CanFrame reply = rig.request(canopen::sdo_upload_segment_request(kNode, true));  // must start with 0
  EXPECT_EQ(reply.data[0], 0x80);
  EXPECT_EQ(get_u32(reply, 4), canopen::kAbortToggle);
  EXPECT_EQ(get_u16(reply, 1), 0x1008) << "the abort names the object of the transfer";
  // The transfer is over: a segment request now is a protocol error.
  reply = rig.request(canopen::sdo_upload_segment_request(kNode, false));
  EXPECT_EQ(get_u32(reply, 4), canopen::kAbortCommand);
  // Download: repeated toggle.
  ASSERT_EQ(rig.request(canopen::sdo_initiate_download_segmented(kNode, {0x2001, 0}, 14)).data[0], 0x60);
  const std::uint8_t seven[7] = {'a', 'b', 'c', 'd', 'e', 'f', 'g'};
  EXPECT_EQ(rig.request(canopen::sdo_download_segment(kNode, false, seven, 7, false)).data[0], 0x20);
  reply = rig.request(canopen::sdo_download_segment(kNode, false, seven, 7, true));
  EXPECT_EQ(get_u32(reply, 4), canopen::kAbortToggle);
  // A client that goes quiet mid-transfer gets an abort after the server's timeout.
  ASSERT_EQ(rig.request(canopen::sdo_upload_request(kNode, {0x100A, 0})).data[0], 0x41);
  const std::size_t before = rig.sent.size();
  rig.advance(900'000'000);
  EXPECT_EQ(rig.frames(canopen::sdo_tx_id(kNode), before).size(), 0u);
  rig.advance(200'000'000);
  const std::vector<CanFrame> timeout = rig.frames(canopen::sdo_tx_id(kNode), before);
  ASSERT_EQ(timeout.size(), 1u);
  EXPECT_EQ(timeout[0].data[0], 0x80);
  EXPECT_EQ(get_u32(timeout[0], 4), canopen::kAbortTimeout);
  EXPECT_EQ(get_u16(timeout[0], 1), 0x100A);
  // An expedited request in between ends a transfer without confusing the next one.
  ASSERT_EQ(rig.request(canopen::sdo_upload_request(kNode, {0x1008, 0})).data[0], 0x41);
  EXPECT_EQ(rig.read_value(kNode, {0x1000, 0}), 0x00020192u);
  std::string text;
  ASSERT_EQ(rig.upload_text(kNode, {0x1008, 0}, text), 0u);
  EXPECT_EQ(text, "arkin-arm");
}

TEST(DriveNodeSdo, SegmentedTransfersAndEventDrivenTpdosDoNotAllocate) {
  ASSERT_TRUE(arkin::heap_guard::active());
  DriveRig rig;
  map_tpdo(rig, 0xFF, 10, 5);  // event-driven, inhibit 1 ms, event timer 5 ms
  rig.nmt(NmtCommand::kStart);
  const std::uint8_t abc[3] = {'a', 'b', 'c'};
  std::uint64_t allocations = 0, frames = 0, tpdos = 0;
  {
    arkin::heap_guard::Scope guard;
    auto exchange = [&](const CanFrame& request) {
      (void)rig.client().send(request);
      rig.arm->step(rig.now);
      CanFrame f;
      while (rig.client().receive(f)) {
        ++frames;
        tpdos += f.id == canopen::tpdo1_id(kNode) ? 1 : 0;
      }
    };
    for (int k = 0; k < 200; ++k) {
      exchange(canopen::sdo_upload_request(kNode, {0x1008, 0}));
      exchange(canopen::sdo_upload_segment_request(kNode, false));
      exchange(canopen::sdo_upload_segment_request(kNode, true));
      exchange(canopen::sdo_initiate_download_segmented(kNode, {0x2001, 0}, 3));
      exchange(canopen::sdo_download_segment(kNode, false, abc, 3, true));
      exchange(make_frame(canopen::kSync, {}));
      rig.now += 1'000'000;
    }
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(frames - tpdos, 200u * 5u) << "every SDO request answered";
  EXPECT_GE(tpdos, 200u / 5u) << "event timer 5 ms over 200 ms";
}

}  // namespace
