#include <gtest/gtest.h>

#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/sdo_protocol.hpp"
#include "hal/master/bus_config.hpp"
#include "hal/master/can_cycle.hpp"

namespace {

using namespace arkin::hal;
using namespace arkin::hal::canopen;

TEST(SdoProtocol, ExpeditedDownloadCarriesSizeIndexAndValue) {
  const CanFrame f = sdo_download_request(5, {0x1600, 1}, 0x60400010, 4);
  EXPECT_EQ(f.id, 0x605u);
  ASSERT_EQ(f.len, 8);
  EXPECT_EQ(f.data[0], 0x23);
  EXPECT_EQ(f.data[1], 0x00);
  EXPECT_EQ(f.data[2], 0x16);
  EXPECT_EQ(f.data[3], 0x01);
  EXPECT_EQ(get_u32(f, 4), 0x60400010u);
  EXPECT_EQ(sdo_download_request(5, {0x6040, 0}, 0x000F, 2).data[0], 0x2B);
  EXPECT_EQ(sdo_download_request(5, {0x6060, 0}, 8, 1).data[0], 0x2F);
  const SdoMessage m = decode_sdo(sdo_download_request(5, {0x6060, 0}, 0x1234508, 1), true);
  EXPECT_EQ(m.kind, SdoMessage::Kind::kDownloadRequest);
  EXPECT_EQ(m.size, 1);
  EXPECT_EQ(m.value, 0x08u);  // only the indicated byte
}

TEST(SdoProtocol, UploadResponseAndAbortDecode) {
  const SdoMessage up = decode_sdo(sdo_upload_response(3, {0x6041, 0}, 0x0237, 2), false);
  EXPECT_EQ(up.kind, SdoMessage::Kind::kUploadResponse);
  EXPECT_EQ(up.at, (SdoAddress{0x6041, 0}));
  EXPECT_EQ(up.value, 0x0237u);
  EXPECT_EQ(up.size, 2);
  const CanFrame abort_frame = sdo_abort(sdo_tx_id(3), {0x2000, 0}, kAbortNoObject);
  EXPECT_EQ(abort_frame.data[0], 0x80);
  const SdoMessage ab = decode_sdo(abort_frame, false);
  EXPECT_EQ(ab.kind, SdoMessage::Kind::kAbort);
  EXPECT_EQ(ab.value, 0x06020000u);
  EXPECT_STREQ(describe_sdo_abort(ab.value), "object does not exist in the object dictionary");
  EXPECT_EQ(decode_sdo(sdo_download_response(3, {0x1017, 0}), false).kind, SdoMessage::Kind::kDownloadResponse);
  EXPECT_EQ(decode_sdo(sdo_upload_request(3, {0x1018, 1}), true).kind, SdoMessage::Kind::kUploadRequest);
}

TEST(SdoProtocol, ShortOrSegmentedFramesAreNotExpedited) {
  CanFrame f = sdo_upload_request(1, {0x1000, 0});
  f.len = 7;
  EXPECT_EQ(decode_sdo(f, true).kind, SdoMessage::Kind::kInvalid);
  CanFrame seg = sdo_download_request(1, {0x1008, 0}, 0, 4);
  seg.data[0] = 0x21;  // initiate download, segmented, size indicated
  EXPECT_EQ(decode_sdo(seg, true).kind, SdoMessage::Kind::kSegmented);
}

TEST(CobId, PredefinedConnectionSetAndSyncCounter) {
  EXPECT_EQ(tpdo1_id(6), 0x186u);
  EXPECT_EQ(rpdo1_id(6), 0x206u);
  EXPECT_EQ(emcy_id(6), 0x86u);
  EXPECT_EQ(heartbeat_id(0x7F), 0x77Fu);
  EXPECT_EQ(next_sync_counter(0, 240), 1);
  EXPECT_EQ(next_sync_counter(239, 240), 240);
  EXPECT_EQ(next_sync_counter(240, 240), 1);
}

TEST(BusConfig, DefaultIsValidAndValidationNamesTheField) {
  CanBusConfig c = default_bus_config(1, 6, 4'000'000);
  EXPECT_EQ(validate(c), "");
  EXPECT_EQ(master_filters(c).size(), 24u);
  c.drives[3].node_id = 2;
  EXPECT_EQ(validate(c), "drives[3].node_id: used twice");
  c = default_bus_config(1, 6, 4'000'000);
  c.gate.limits[1].q_min = 5.0;
  EXPECT_EQ(validate(c), "drives[1].limits: expected q_min < q_max");
  c = default_bus_config(1, 6, 4'000'000);
  c.drives[0].node_id = 0x7F;
  EXPECT_EQ(validate(c), "drives[0].node_id: equals the master's node id");
}

TEST(BusLoad, FrameBitsAndCycleArithmetic) {
  // 11-bit data frame: 44 + 8n bits unstuffed + IFS; worst-case stuffing adds (34 + 8n - 1) / 4.
  EXPECT_EQ(frame_bits(8), 98u + 24u + 13u);
  EXPECT_EQ(frame_bits(0), 34u + 8u + 13u);
  EXPECT_EQ(cycle_bits_on_wire(6), 6u * 2u * frame_bits(6) + frame_bits(1));
}

}  // namespace
