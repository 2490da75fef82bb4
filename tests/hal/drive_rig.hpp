// The virtual arm alone on the loopback bus, driven frame by frame as a test client (no master), on
// simulated time: NMT, SYNC and SDO requests in, everything the drives send collected. Includes a small SDO
// client that reads and writes objects of any size (expedited or segmented, CiA 301 §7.2.4.3).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hal/can/loopback_bus.hpp"
#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/sdo_protocol.hpp"
#include "hal/virtual_arm/virtual_arm.hpp"

namespace arkin::hal::testing {

struct DriveRig {
  static constexpr std::int64_t kStep = 1'000'000;  // the arm is stepped every simulated millisecond
  std::unique_ptr<LoopbackBus> bus = std::make_unique<LoopbackBus>(2);
  ArmModel model;
  std::unique_ptr<VirtualArm> arm;
  std::int64_t now = 1'000'000'000;
  std::vector<CanFrame> sent;  // everything the arm sent, in order (frames taken as SDO replies included)

  explicit DriveRig(const ArmModel& m = default_arm_model(1, 1)) : model(m) {
    arm = std::make_unique<VirtualArm>(model, bus->endpoint(1));
    step();  // boot-up
  }
  LoopbackEndpoint& client() { return bus->endpoint(0); }
  const DriveNode& node(std::size_t i = 0) const { return arm->node(i); }

  void step() {
    arm->step(now);
    CanFrame f;
    while (client().receive(f)) sent.push_back(f);
  }
  // Lets `ns` of simulated time pass, stepping the arm every millisecond.
  void advance(std::int64_t ns) {
    for (std::int64_t end = now + ns; now < end;) {
      now += kStep < end - now ? kStep : end - now;
      step();
    }
  }
  void send(const CanFrame& f) {
    (void)client().send(f);
    step();
  }
  void nmt(canopen::NmtCommand command, int node_id = 0) {
    send(make_frame(canopen::kNmt, {static_cast<std::uint8_t>(command), static_cast<std::uint8_t>(node_id)}));
  }
  void sync() { send(make_frame(canopen::kSync, {})); }
  // Frames sent since `from` (an index into `sent`) with identifier `id`.
  std::vector<CanFrame> frames(std::uint32_t id, std::size_t from = 0) const {
    std::vector<CanFrame> out;
    for (std::size_t i = from; i < sent.size(); ++i) {
      if (sent[i].id == id) out.push_back(sent[i]);
    }
    return out;
  }
  // One SDO request and the reply (id 0 when none came).
  CanFrame request(const CanFrame& f) {
    const std::size_t before = sent.size();
    send(f);
    for (std::size_t i = before; i < sent.size(); ++i) {
      if ((sent[i].id & 0x780) == canopen::kSdoTxBase) return sent[i];
    }
    return CanFrame{};
  }
  // Expedited write; the abort code (0 = written, kAbortTimeout = no reply).
  std::uint32_t write(int node_id, canopen::SdoAddress at, std::uint32_t value, int size) {
    const CanFrame reply = request(canopen::sdo_download_request(node_id, at, value, size));
    if (reply.id == 0) return canopen::kAbortTimeout;
    const canopen::SdoMessage m = canopen::decode_sdo(reply, false);
    if (m.kind == canopen::SdoMessage::Kind::kAbort) return m.value;
    return m.kind == canopen::SdoMessage::Kind::kDownloadResponse ? 0u : canopen::kAbortCommand;
  }
  // Expedited read of a numeric object; the abort code.
  std::uint32_t read(int node_id, canopen::SdoAddress at, std::uint32_t& value) {
    const CanFrame reply = request(canopen::sdo_upload_request(node_id, at));
    if (reply.id == 0) return canopen::kAbortTimeout;
    const canopen::SdoMessage m = canopen::decode_sdo(reply, false);
    if (m.kind == canopen::SdoMessage::Kind::kAbort) return m.value;
    value = m.value;
    return m.kind == canopen::SdoMessage::Kind::kUploadResponse ? 0u : canopen::kAbortCommand;
  }
  std::uint32_t read_value(int node_id, canopen::SdoAddress at) {
    std::uint32_t v = 0xDEADBEEF;
    (void)read(node_id, at, v);
    return v;
  }

  // Client side of an upload of any size: expedited when the server answers so, else segmented.
  std::uint32_t upload_bytes(int node_id, canopen::SdoAddress at, std::vector<std::uint8_t>& out) {
    using SK = canopen::SdoSegmentMessage::Kind;
    out.clear();
    CanFrame reply = request(canopen::sdo_upload_request(node_id, at));
    if (reply.id == 0) return canopen::kAbortTimeout;
    const canopen::SdoMessage m = canopen::decode_sdo(reply, false);
    if (m.kind == canopen::SdoMessage::Kind::kAbort) return m.value;
    if (m.kind == canopen::SdoMessage::Kind::kUploadResponse) {
      const int n = m.size == 0 ? 4 : m.size;
      for (int i = 0; i < n; ++i) out.push_back(static_cast<std::uint8_t>(m.value >> (8 * i)));
      return 0;
    }
    const canopen::SdoSegmentMessage init = canopen::decode_sdo_segmented(reply, false);
    if (init.kind != SK::kInitiateUploadResponse || init.at != at) return canopen::kAbortCommand;
    bool toggle = false;
    for (int segments = 0; segments < 1000; ++segments) {
      reply = request(canopen::sdo_upload_segment_request(node_id, toggle));
      if (reply.id == 0) return canopen::kAbortTimeout;
      if (canopen::decode_sdo(reply, false).kind == canopen::SdoMessage::Kind::kAbort) return get_u32(reply, 4);
      const canopen::SdoSegmentMessage seg = canopen::decode_sdo_segmented(reply, false);
      if (seg.kind != SK::kUploadSegment || seg.toggle != toggle) return canopen::kAbortToggle;
      out.insert(out.end(), seg.data, seg.data + seg.length);
      toggle = !toggle;
      if (seg.last) break;
    }
    if (init.size_indicated && out.size() != init.size) return canopen::kAbortLength;
    return 0;
  }
  std::uint32_t upload_text(int node_id, canopen::SdoAddress at, std::string& text) {
    std::vector<std::uint8_t> bytes;
    const std::uint32_t code = upload_bytes(node_id, at, bytes);
    text.assign(bytes.begin(), bytes.end());
    return code;
  }
  // Client side of a segmented download (always segmented, size indicated).
  std::uint32_t download_segmented(int node_id, canopen::SdoAddress at, const std::vector<std::uint8_t>& data) {
    using SK = canopen::SdoSegmentMessage::Kind;
    CanFrame reply =
        request(canopen::sdo_initiate_download_segmented(node_id, at, static_cast<std::uint32_t>(data.size())));
    if (reply.id == 0) return canopen::kAbortTimeout;
    canopen::SdoMessage m = canopen::decode_sdo(reply, false);
    if (m.kind == canopen::SdoMessage::Kind::kAbort) return m.value;
    if (m.kind != canopen::SdoMessage::Kind::kDownloadResponse) return canopen::kAbortCommand;
    bool toggle = false;
    std::size_t at_byte = 0;
    do {
      const int n = static_cast<int>(std::min<std::size_t>(data.size() - at_byte, canopen::kSdoSegmentBytes));
      const bool last = at_byte + static_cast<std::size_t>(n) >= data.size();
      reply = request(canopen::sdo_download_segment(node_id, toggle, data.data() + at_byte, n, last));
      if (reply.id == 0) return canopen::kAbortTimeout;
      m = canopen::decode_sdo(reply, false);
      if (m.kind == canopen::SdoMessage::Kind::kAbort) return m.value;
      const canopen::SdoSegmentMessage seg = canopen::decode_sdo_segmented(reply, false);
      if (seg.kind != SK::kDownloadSegmentResponse || seg.toggle != toggle) return canopen::kAbortToggle;
      at_byte += static_cast<std::size_t>(n);
      toggle = !toggle;
    } while (at_byte < data.size());
    return 0;
  }
};

}  // namespace arkin::hal::testing
