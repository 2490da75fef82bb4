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

}  // namespace arkin::hal::canopen
