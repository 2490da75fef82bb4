// SDO (CiA 301 §7.2.4): the 8-byte request/response frames and the abort codes, for both the client
// (master) and the server (virtual drive). Expedited transfers carry at most 4 bytes, little-endian;
// segmented transfers (initiate + segments of 7 bytes with a toggle bit) carry objects of any size.
#pragma once

#include <cstdint>

#include "hal/can/can_frame.hpp"

namespace arkin::hal::canopen {

// Abort codes (CiA 301 table 22) used here.
enum SdoAbort : std::uint32_t {
  kAbortNone = 0,
  kAbortToggle = 0x05030000,  // toggle bit not alternated
  kAbortTimeout = 0x05040000,
  kAbortCommand = 0x05040001,  // client/server command specifier not valid
  kAbortOutOfMemory = 0x05040005,
  kAbortUnsupportedAccess = 0x06010000,
  kAbortWriteOnly = 0x06010001,
  kAbortReadOnly = 0x06010002,
  kAbortNoObject = 0x06020000,
  kAbortNotMappable = 0x06040041,
  kAbortPdoLength = 0x06040042,  // mapped objects exceed the PDO length
  kAbortLength = 0x06070010,     // data type length does not match
  kAbortLengthTooHigh = 0x06070012,
  kAbortNoSubIndex = 0x06090011,
  kAbortValueRange = 0x06090030,
  kAbortGeneral = 0x08000000,
  kAbortDeviceState = 0x08000022,  // not in the present device state
};

const char* describe_sdo_abort(std::uint32_t code) noexcept;

struct SdoAddress {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  friend bool operator==(SdoAddress, SdoAddress) = default;
};

// Client requests (to 0x600 + node).
CanFrame sdo_download_request(int node, SdoAddress at, std::uint32_t value, int size) noexcept;  // size 1..4
CanFrame sdo_upload_request(int node, SdoAddress at) noexcept;
// Server responses (to 0x580 + node).
CanFrame sdo_download_response(int node, SdoAddress at) noexcept;
CanFrame sdo_upload_response(int node, SdoAddress at, std::uint32_t value, int size) noexcept;
CanFrame sdo_abort(std::uint32_t cob_id, SdoAddress at, std::uint32_t code) noexcept;

// A decoded SDO frame (either direction).
struct SdoMessage {
  enum class Kind : std::uint8_t {
    kInvalid,
    kDownloadRequest,   // client writes `value` (size bytes; 0 = size not indicated)
    kUploadRequest,     // client reads
    kDownloadResponse,  // server confirms a write
    kUploadResponse,    // server returns `value`
    kAbort,             // either side aborts with `value` = abort code
    kSegmented,         // a segmented/block transfer: decode it with decode_sdo_segmented
  };
  Kind kind = Kind::kInvalid;
  SdoAddress at;
  std::uint32_t value = 0;
  int size = 0;
};
// `from_client`: the frame came on 0x600+node (requests) rather than 0x580+node (responses).
SdoMessage decode_sdo(const CanFrame& frame, bool from_client) noexcept;

// Segmented transfer frames. A segment carries 1..7 data bytes; `last` ends the transfer; the toggle bit
// alternates 0, 1, 0, ... from the first segment on, and the response echoes it.
inline constexpr int kSdoSegmentBytes = 7;
// Client: initiate a segmented download of `size` bytes (size indicated).
CanFrame sdo_initiate_download_segmented(int node, SdoAddress at, std::uint32_t size) noexcept;
CanFrame sdo_download_segment(int node, bool toggle, const std::uint8_t* data, int length, bool last) noexcept;
CanFrame sdo_upload_segment_request(int node, bool toggle) noexcept;
// Server: the upload will be segmented, `size` bytes (size indicated).
CanFrame sdo_initiate_upload_segmented_response(int node, SdoAddress at, std::uint32_t size) noexcept;
CanFrame sdo_download_segment_response(int node, bool toggle) noexcept;
CanFrame sdo_upload_segment(int node, bool toggle, const std::uint8_t* data, int length, bool last) noexcept;

struct SdoSegmentMessage {
  enum class Kind : std::uint8_t {
    kInvalid,
    kInitiateDownload,         // client: segmented download of `size` bytes (when size_indicated)
    kInitiateUploadResponse,   // server: segmented upload of `size` bytes (when size_indicated)
    kDownloadSegment,          // client: data, toggle, last
    kDownloadSegmentResponse,  // server: toggle
    kUploadSegmentRequest,     // client: toggle
    kUploadSegment,            // server: data, toggle, last
  };
  Kind kind = Kind::kInvalid;
  SdoAddress at;  // initiate frames only
  bool size_indicated = false;
  std::uint32_t size = 0;
  bool toggle = false;
  bool last = false;
  int length = 0;  // data bytes of a segment, 0..7
  std::uint8_t data[kSdoSegmentBytes] = {};
};
// The segmented frames decode_sdo reports as kSegmented (block transfers stay kInvalid here).
SdoSegmentMessage decode_sdo_segmented(const CanFrame& frame, bool from_client) noexcept;

}  // namespace arkin::hal::canopen
