#include "hal/canopen/sdo_protocol.hpp"

#include "hal/canopen/cob_id.hpp"

namespace arkin::hal::canopen {

namespace {

CanFrame sdo_frame(std::uint32_t id, std::uint8_t command, SdoAddress at, std::uint32_t data) noexcept {
  CanFrame f;
  f.id = id;
  f.len = 8;
  f.data[0] = command;
  put_u16(f, 1, at.index);
  f.data[3] = at.sub;
  put_u32(f, 4, data);
  return f;
}

std::uint32_t masked(std::uint32_t value, int size) noexcept {
  return size >= 4 ? value : (value & ((1u << (8 * size)) - 1u));
}

// Expedited with size indicated: e = 1, s = 1, n = 4 - size in bits 3..2.
std::uint8_t expedited_bits(int size) noexcept {
  return static_cast<std::uint8_t>(0x03 | ((4 - size) << 2));
}

}  // namespace

const char* to_string(NmtState state) noexcept {
  switch (state) {
    case NmtState::kBootUp: return "boot-up";
    case NmtState::kStopped: return "stopped";
    case NmtState::kOperational: return "operational";
    case NmtState::kPreOperational: return "pre-operational";
  }
  return "unknown";
}

const char* describe_sdo_abort(std::uint32_t code) noexcept {
  switch (code) {
    case kAbortNone: return "no abort";
    case kAbortToggle: return "toggle bit not alternated";
    case kAbortOutOfMemory: return "out of memory";
    case kAbortLengthTooHigh: return "data type does not match, length of service parameter too high";
    case kAbortTimeout: return "SDO protocol timed out";
    case kAbortCommand: return "command specifier not valid or unknown";
    case kAbortUnsupportedAccess: return "unsupported access to an object";
    case kAbortWriteOnly: return "attempt to read a write only object";
    case kAbortReadOnly: return "attempt to write a read only object";
    case kAbortNoObject: return "object does not exist in the object dictionary";
    case kAbortNotMappable: return "object cannot be mapped to the PDO";
    case kAbortPdoLength: return "number and length of mapped objects exceed PDO length";
    case kAbortLength: return "data type does not match, length of service parameter does not match";
    case kAbortNoSubIndex: return "sub-index does not exist";
    case kAbortValueRange: return "invalid value for parameter";
    case kAbortGeneral: return "general error";
    case kAbortDeviceState: return "data cannot be transferred because of the present device state";
    default: return "unknown abort code";
  }
}

CanFrame sdo_download_request(int node, SdoAddress at, std::uint32_t value, int size) noexcept {
  size = size < 1 ? 1 : (size > 4 ? 4 : size);
  return sdo_frame(sdo_rx_id(node), static_cast<std::uint8_t>(0x20 | expedited_bits(size)), at, masked(value, size));
}
CanFrame sdo_upload_request(int node, SdoAddress at) noexcept {
  return sdo_frame(sdo_rx_id(node), 0x40, at, 0);
}
CanFrame sdo_download_response(int node, SdoAddress at) noexcept {
  return sdo_frame(sdo_tx_id(node), 0x60, at, 0);
}
CanFrame sdo_upload_response(int node, SdoAddress at, std::uint32_t value, int size) noexcept {
  size = size < 1 ? 1 : (size > 4 ? 4 : size);
  return sdo_frame(sdo_tx_id(node), static_cast<std::uint8_t>(0x40 | expedited_bits(size)), at, masked(value, size));
}
CanFrame sdo_abort(std::uint32_t cob_id, SdoAddress at, std::uint32_t code) noexcept {
  return sdo_frame(cob_id, 0x80, at, code);
}

SdoMessage decode_sdo(const CanFrame& frame, bool from_client) noexcept {
  SdoMessage m;
  if (frame.len != 8 || (frame.flags & (CanFrame::kRemote | CanFrame::kFd | CanFrame::kError))) return m;
  const std::uint8_t cmd = frame.data[0];
  const std::uint8_t ccs = cmd >> 5;
  m.at.index = get_u16(frame, 1);
  m.at.sub = frame.data[3];
  m.value = get_u32(frame, 4);
  const bool expedited = (cmd & 0x02) != 0;
  const bool size_indicated = (cmd & 0x01) != 0;
  const int size = expedited ? (size_indicated ? 4 - ((cmd >> 2) & 0x03) : 0) : 0;
  if (ccs == 4) {  // abort, either direction
    m.kind = SdoMessage::Kind::kAbort;
    return m;
  }
  if (from_client) {
    if (ccs == 1) {  // initiate download
      if (!expedited) {
        m.kind = SdoMessage::Kind::kSegmented;
        return m;
      }
      m.kind = SdoMessage::Kind::kDownloadRequest;
      m.size = size;
      if (size > 0) m.value = masked(m.value, size);
    } else if (ccs == 2) {  // initiate upload
      m.kind = SdoMessage::Kind::kUploadRequest;
    } else {
      m.kind =
          (ccs == 0 || ccs == 3 || ccs == 5 || ccs == 6) ? SdoMessage::Kind::kSegmented : SdoMessage::Kind::kInvalid;
    }
    return m;
  }
  if (ccs == 3) {
    m.kind = SdoMessage::Kind::kDownloadResponse;
  } else if (ccs == 2) {
    if (!expedited) {
      m.kind = SdoMessage::Kind::kSegmented;
      return m;
    }
    m.kind = SdoMessage::Kind::kUploadResponse;
    m.size = size;
    if (size > 0) m.value = masked(m.value, size);
  } else {
    m.kind = (ccs == 0 || ccs == 1 || ccs == 5 || ccs == 6) ? SdoMessage::Kind::kSegmented : SdoMessage::Kind::kInvalid;
  }
  return m;
}

namespace {

// Segment command byte: specifier in bits 7..5, toggle in bit 4, bytes without data in 3..1, last in 0.
CanFrame segment_frame(std::uint32_t id, std::uint8_t specifier, bool toggle, const std::uint8_t* data, int length,
                       bool last) noexcept {
  length = length < 0 ? 0 : (length > kSdoSegmentBytes ? kSdoSegmentBytes : length);
  CanFrame f;
  f.id = id;
  f.len = 8;
  f.data[0] = static_cast<std::uint8_t>((specifier << 5) | (toggle ? 0x10 : 0) | ((kSdoSegmentBytes - length) << 1) |
                                        (last ? 1 : 0));
  for (int i = 0; i < length; ++i) f.data[1 + i] = data[i];
  return f;
}

CanFrame toggle_frame(std::uint32_t id, std::uint8_t specifier, bool toggle) noexcept {
  CanFrame f;
  f.id = id;
  f.len = 8;
  f.data[0] = static_cast<std::uint8_t>((specifier << 5) | (toggle ? 0x10 : 0));
  return f;
}

}  // namespace

CanFrame sdo_initiate_download_segmented(int node, SdoAddress at, std::uint32_t size) noexcept {
  return sdo_frame(sdo_rx_id(node), 0x21, at, size);  // e = 0, s = 1: size in bytes 4..7
}
CanFrame sdo_download_segment(int node, bool toggle, const std::uint8_t* data, int length, bool last) noexcept {
  return segment_frame(sdo_rx_id(node), 0, toggle, data, length, last);
}
CanFrame sdo_upload_segment_request(int node, bool toggle) noexcept {
  return toggle_frame(sdo_rx_id(node), 3, toggle);
}
CanFrame sdo_initiate_upload_segmented_response(int node, SdoAddress at, std::uint32_t size) noexcept {
  return sdo_frame(sdo_tx_id(node), 0x41, at, size);
}
CanFrame sdo_download_segment_response(int node, bool toggle) noexcept {
  return toggle_frame(sdo_tx_id(node), 1, toggle);
}
CanFrame sdo_upload_segment(int node, bool toggle, const std::uint8_t* data, int length, bool last) noexcept {
  return segment_frame(sdo_tx_id(node), 0, toggle, data, length, last);
}

SdoSegmentMessage decode_sdo_segmented(const CanFrame& frame, bool from_client) noexcept {
  using Kind = SdoSegmentMessage::Kind;
  SdoSegmentMessage m;
  if (frame.len != 8 || (frame.flags & (CanFrame::kRemote | CanFrame::kFd | CanFrame::kError))) return m;
  const std::uint8_t cmd = frame.data[0];
  const std::uint8_t specifier = cmd >> 5;
  const bool expedited = (cmd & 0x02) != 0;
  m.toggle = (cmd & 0x10) != 0;
  auto initiate = [&](Kind kind) {
    m.kind = kind;
    m.at.index = get_u16(frame, 1);
    m.at.sub = frame.data[3];
    m.size_indicated = (cmd & 0x01) != 0;
    m.size = m.size_indicated ? get_u32(frame, 4) : 0;
    m.toggle = false;
  };
  auto segment = [&](Kind kind) {
    m.kind = kind;
    m.last = (cmd & 0x01) != 0;
    m.length = kSdoSegmentBytes - ((cmd >> 1) & 0x07);
    for (int i = 0; i < m.length; ++i) m.data[i] = frame.data[1 + i];
  };
  if (from_client) {
    if (specifier == 1 && !expedited) initiate(Kind::kInitiateDownload);
    if (specifier == 0) segment(Kind::kDownloadSegment);
    if (specifier == 3) m.kind = Kind::kUploadSegmentRequest;
  } else {
    if (specifier == 2 && !expedited) initiate(Kind::kInitiateUploadResponse);
    if (specifier == 0) segment(Kind::kUploadSegment);
    if (specifier == 1) m.kind = Kind::kDownloadSegmentResponse;
  }
  return m;
}

}  // namespace arkin::hal::canopen
