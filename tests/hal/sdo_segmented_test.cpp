// Segmented SDO frames (CiA 301 §7.2.4.3): command bytes, toggle, unused-byte count and last flag, both
// directions; and that decode_sdo still hands them over as kSegmented (expedited decoding unchanged).
#include <gtest/gtest.h>

#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/sdo_protocol.hpp"

namespace {

using namespace arkin::hal;
using namespace arkin::hal::canopen;
using Kind = SdoSegmentMessage::Kind;

TEST(SdoSegmented, InitiateFramesCarryTheSize) {
  const CanFrame down = sdo_initiate_download_segmented(4, {0x2001, 0}, 22);
  EXPECT_EQ(down.id, 0x604u);
  EXPECT_EQ(down.data[0], 0x21);
  EXPECT_EQ(get_u16(down, 1), 0x2001);
  EXPECT_EQ(get_u32(down, 4), 22u);
  EXPECT_EQ(decode_sdo(down, true).kind, SdoMessage::Kind::kSegmented);
  const SdoSegmentMessage d = decode_sdo_segmented(down, true);
  EXPECT_EQ(d.kind, Kind::kInitiateDownload);
  EXPECT_EQ(d.at, (SdoAddress{0x2001, 0}));
  EXPECT_TRUE(d.size_indicated);
  EXPECT_EQ(d.size, 22u);

  const CanFrame up = sdo_initiate_upload_segmented_response(4, {0x1008, 0}, 9);
  EXPECT_EQ(up.id, 0x584u);
  EXPECT_EQ(up.data[0], 0x41);
  EXPECT_EQ(decode_sdo(up, false).kind, SdoMessage::Kind::kSegmented);
  const SdoSegmentMessage u = decode_sdo_segmented(up, false);
  EXPECT_EQ(u.kind, Kind::kInitiateUploadResponse);
  EXPECT_EQ(u.size, 9u);
  // Expedited frames are not segmented ones.
  EXPECT_EQ(decode_sdo_segmented(sdo_upload_response(4, {0x1000, 0}, 1, 4), false).kind, Kind::kInvalid);
  EXPECT_EQ(decode_sdo_segmented(sdo_download_request(4, {0x1017, 0}, 1, 2), true).kind, Kind::kInvalid);
}

TEST(SdoSegmented, SegmentsCarryToggleLengthAndLast) {
  const std::uint8_t text[7] = {'a', 'r', 'k', 'i', 'n', '-', 'a'};
  const CanFrame first = sdo_upload_segment(2, false, text, 7, false);
  EXPECT_EQ(first.id, 0x582u);
  EXPECT_EQ(first.data[0], 0x00);
  EXPECT_EQ(first.data[7], 'a');
  const CanFrame last = sdo_upload_segment(2, true, text, 2, true);
  EXPECT_EQ(last.data[0], 0x1B);  // toggle, 5 bytes unused, last
  const SdoSegmentMessage m = decode_sdo_segmented(last, false);
  EXPECT_EQ(m.kind, Kind::kUploadSegment);
  EXPECT_TRUE(m.toggle);
  EXPECT_TRUE(m.last);
  ASSERT_EQ(m.length, 2);
  EXPECT_EQ(m.data[1], 'r');

  EXPECT_EQ(sdo_upload_segment_request(2, true).data[0], 0x70);
  EXPECT_EQ(decode_sdo_segmented(sdo_upload_segment_request(2, true), true).kind, Kind::kUploadSegmentRequest);
  EXPECT_TRUE(decode_sdo_segmented(sdo_upload_segment_request(2, true), true).toggle);
  const CanFrame seg = sdo_download_segment(2, true, text, 3, true);
  EXPECT_EQ(seg.id, 0x602u);
  EXPECT_EQ(seg.data[0], 0x10 | (4 << 1) | 1);
  const SdoSegmentMessage s = decode_sdo_segmented(seg, true);
  EXPECT_EQ(s.kind, Kind::kDownloadSegment);
  EXPECT_EQ(s.length, 3);
  EXPECT_EQ(sdo_download_segment_response(2, true).data[0], 0x30);
  EXPECT_EQ(decode_sdo_segmented(sdo_download_segment_response(2, false), false).kind, Kind::kDownloadSegmentResponse);
  // The download response to an initiate is the expedited one (0x60) for both kinds of transfer.
  EXPECT_EQ(decode_sdo(sdo_download_response(2, {0x2001, 0}), false).kind, SdoMessage::Kind::kDownloadResponse);
  // A short frame is nothing.
  CanFrame short_frame = seg;
  short_frame.len = 4;
  EXPECT_EQ(decode_sdo_segmented(short_frame, true).kind, Kind::kInvalid);
}

}  // namespace
