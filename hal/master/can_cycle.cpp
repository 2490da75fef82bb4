#include "hal/master/can_cycle.hpp"

#include "hal/cia402/drive_state.hpp"

namespace arkin::hal {

namespace {

using canopen::NmtState;

int node_index(const CanBusConfig& c, int node) noexcept {
  for (std::size_t j = 0; j < c.nodes; ++j) {
    if (c.drives[j].node_id == node) return static_cast<int>(j);
  }
  return -1;
}

bool plain_data(const CanFrame& f) noexcept {
  return (f.flags & (CanFrame::kExtended | CanFrame::kRemote | CanFrame::kFd | CanFrame::kError)) == 0;
}

}  // namespace

const char* to_string(SafeStopReason reason) noexcept {
  switch (reason) {
    case SafeStopReason::kNone: return "none";
    case SafeStopReason::kHeartbeatLost: return "heartbeat lost";
    case SafeStopReason::kEmergency: return "emergency (EMCY)";
    case SafeStopReason::kDriveFault: return "drive left operation enabled";
    case SafeStopReason::kBusOff: return "bus-off";
    case SafeStopReason::kSendFailed: return "transmit failed";
    case SafeStopReason::kOperatorStop: return "stop requested";
    case SafeStopReason::kTpdoLost: return "TPDOs lost";
  }
  return "unknown";
}

void master_reset(const CanBusConfig& config, MasterWorkspace& ws) noexcept {
  ws.nodes = {};
  for (std::size_t j = 0; j < config.nodes; ++j) ws.nodes[j].id = config.drives[j].node_id;
  ws.gate = GateState{};
  ws.gated = {};
  ws.last_gate_flags = 0;
  ws.sync_counter = 0;
  ws.sync_outstanding = false;
  ws.next_heartbeat_ns = 0;
  ws.streaming = false;
  ws.safe_stop = SafeStopReason::kNone;
  ws.safe_stop_node = 0;
  ws.safe_stop_code = 0;
  ws.counters = MasterCounters{};
  ws.sdo_node = 0;
  ws.sdo_reply_ready = false;
}

void master_safe_stop(MasterWorkspace& ws, SafeStopReason reason, int node, std::uint16_t code) noexcept {
  if (ws.safe_stop != SafeStopReason::kNone) return;
  ws.safe_stop = reason;
  ws.safe_stop_node = node;
  ws.safe_stop_code = code;
}

void master_handle_frame(const CanBusConfig& config, MasterWorkspace& ws, const CanFrame& f,
                         std::int64_t now_ns) noexcept {
  ++ws.counters.frames_received;
  if (!plain_data(f)) {
    ++ws.counters.unexpected;
    return;
  }
  const std::uint32_t function = f.id & 0x780;
  const int node = static_cast<int>(f.id & 0x7F);
  const int j = node_index(config, node);
  if (j < 0 || f.id == canopen::kSync) {
    ++ws.counters.unexpected;
    return;
  }
  NodeRuntime& n = ws.nodes[static_cast<std::size_t>(j)];
  switch (function) {
    case canopen::kTpdo1Base: {
      if (f.len != 6) {
        ++ws.counters.malformed;
        return;
      }
      n.statusword = get_u16(f, 0);
      n.position_counts = static_cast<std::int32_t>(get_u32(f, 2));
      n.position_valid = true;
      ++n.tpdo_received;
      n.tpdo_since_sync = true;
      return;
    }
    case canopen::kHeartbeatBase: {
      if (f.len != 1) {
        ++ws.counters.malformed;
        return;
      }
      const auto state = static_cast<NmtState>(f.data[0]);
      if (state != NmtState::kBootUp && state != NmtState::kStopped && state != NmtState::kOperational &&
          state != NmtState::kPreOperational) {
        ++ws.counters.malformed;
        return;
      }
      if (state == NmtState::kBootUp) n.booted = true;
      n.nmt = state;
      n.heartbeat_seen = true;
      n.last_heartbeat_ns = now_ns;
      if (ws.streaming && state != NmtState::kOperational) {
        // A drive that rebooted or was stopped mid-stream no longer follows the RPDOs.
        master_safe_stop(ws, SafeStopReason::kHeartbeatLost, node, static_cast<std::uint16_t>(state));
      }
      return;
    }
    case canopen::kEmcyBase: {
      if (f.len != 8) {
        ++ws.counters.malformed;
        return;
      }
      const std::uint16_t code = get_u16(f, 0);
      n.last_emcy_code = code;
      ++n.emcy_count;
      if (code != canopen::kEmcyNoError && ws.streaming) master_safe_stop(ws, SafeStopReason::kEmergency, node, code);
      return;
    }
    case canopen::kSdoTxBase: {
      if (f.len != 8) {
        ++ws.counters.malformed;
        return;
      }
      // A late answer to a request that timed out (the drive was busy) comes when nothing is pending, after the
      // answer to the repeated request, or during a later transfer, naming its own object or answering the other
      // kind of request: stale, ignored. (One to the same object and kind cannot be told apart: a read then
      // returns the value of a moment earlier, which only delays what a poll waits for.)
      const canopen::SdoMessage reply = canopen::decode_sdo(f, false);
      using Kind = canopen::SdoMessage::Kind;
      const bool about_another = reply.kind != Kind::kInvalid && !(reply.at == ws.sdo_at);
      const bool other_kind = reply.kind == (ws.sdo_upload ? Kind::kDownloadResponse : Kind::kUploadResponse);
      if (ws.sdo_node != node || ws.sdo_reply_ready || about_another || other_kind) {
        ++ws.counters.sdo_stale;
        return;
      }
      ws.sdo_reply = reply;
      ws.sdo_reply_ready = true;
      return;
    }
    default: ++ws.counters.unexpected; return;
  }
}

CycleResult run_can_cycle(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, const JointArray& request,
                          std::int64_t request_stamp_ns, std::int64_t now_ns) noexcept {
  CycleResult result;
  ++ws.counters.cycles;

  // 1. Drain what arrived since the last cycle (the TPDOs answering the last SYNC among it).
  CanFrame frame;
  std::size_t drained = 0;
  while (drained < limits::kDrainPerCycle && bus.receive(frame)) {
    master_handle_frame(config, ws, frame, now_ns);
    ++drained;
  }
  if (drained == limits::kDrainPerCycle) ++ws.counters.drain_capped;
  result.frames_received = static_cast<std::uint32_t>(drained);

  // 2. Watchdogs.
  if (bus.bus_status().bus_off) master_safe_stop(ws, SafeStopReason::kBusOff, 0, 0);
  for (std::size_t j = 0; j < config.nodes; ++j) {
    NodeRuntime& n = ws.nodes[j];
    if (ws.sync_outstanding && !n.tpdo_since_sync) {
      ++n.tpdo_late;
      ++ws.counters.tpdo_late;
      // One missing TPDO is ordinary on a loaded bus; a drive silent for several SYNCs is not followed.
      if (++n.tpdo_missing_in_row >= lost_tpdo_limit(config) && ws.streaming) {
        master_safe_stop(ws, SafeStopReason::kTpdoLost, n.id, 0);
      }
    } else if (n.tpdo_since_sync) {
      n.tpdo_missing_in_row = 0;
    }
    n.tpdo_since_sync = false;
    if (ws.streaming && n.heartbeat_seen && now_ns - n.last_heartbeat_ns > config.heartbeat_timeout_ns) {
      if (!n.heartbeat_lost) master_safe_stop(ws, SafeStopReason::kHeartbeatLost, n.id, 0);
      n.heartbeat_lost = true;
    }
    if (ws.streaming && n.position_valid &&
        cia402::decode_statusword(n.statusword) != cia402::DriveState::kOperationEnabled) {
      master_safe_stop(ws, SafeStopReason::kDriveFault, n.id, n.statusword);
    }
  }
  const bool stopping = ws.safe_stop != SafeStopReason::kNone;
  result.safe_stop = stopping;

  // 3. The gate: nothing reaches the bus without passing it.
  if (!ws.gate.initialised) {
    JointArray measured{};
    for (std::size_t j = 0; j < config.nodes; ++j) measured[j] = measured_position(config, ws, j);
    gate_reset(config.gate, ws.gate, measured);
  }
  result.gate_flags = stopping ? gate_stop(config.gate, ws.gate, ws.gated)
                               : gate_targets(config.gate, ws.gate, request, request_stamp_ns, now_ns, ws.gated);
  ws.last_gate_flags = result.gate_flags;

  // 4. RPDOs, then SYNC (drives apply the RPDO content on the SYNC that follows it), in one batch.
  std::array<CanFrame, limits::kMaxNodes + 2> out;
  std::size_t count = 0;
  const std::uint16_t controlword = stopping ? cia402::kCmdQuickStop : cia402::kCmdEnableOperation;
  for (std::size_t j = 0; j < config.nodes; ++j) {
    CanFrame& rpdo = out[count++];
    rpdo = CanFrame{};
    rpdo.id = canopen::rpdo1_id(config.drives[j].node_id);
    rpdo.len = 6;
    put_u16(rpdo, 0, controlword);
    put_u32(rpdo, 2, static_cast<std::uint32_t>(cia402::to_counts(config.drives[j].scaling, ws.gated[j])));
  }
  const std::uint8_t next_counter = canopen::next_sync_counter(ws.sync_counter, config.sync_overflow);
  CanFrame& sync = out[count++];
  sync = CanFrame{};
  sync.id = canopen::kSync;
  sync.len = 1;
  sync.data[0] = next_counter;
  const bool heartbeat_due = now_ns >= ws.next_heartbeat_ns;
  if (heartbeat_due) {
    CanFrame& hb = out[count++];
    hb = CanFrame{};
    hb.id = canopen::heartbeat_id(config.master_node_id);
    hb.len = 1;
    hb.data[0] = static_cast<std::uint8_t>(NmtState::kOperational);
  }
  std::size_t sent = 0;
  const Status s = bus.send_batch(out.data(), count, sent);
  if (!s) {
    result.status = s;
    ws.counters.send_failures += count - sent;
  }
  result.frames_sent = static_cast<std::uint32_t>(sent);
  ws.counters.frames_sent += sent;
  ws.counters.rpdo_sent += sent < config.nodes ? sent : config.nodes;
  ws.sync_outstanding = sent > config.nodes;
  if (ws.sync_outstanding) {
    ws.sync_counter = next_counter;
    ++ws.counters.sync_sent;
  }
  if (heartbeat_due && sent == count) {
    ++ws.counters.heartbeats_sent;
    ws.next_heartbeat_ns = now_ns + std::int64_t{config.master_heartbeat_ms} * 1'000'000;
  }
  const bool sent_all = sent == count;
  if (!sent_all && ws.streaming) master_safe_stop(ws, SafeStopReason::kSendFailed, 0, 0);
  return result;
}

std::uint64_t tpdo_lost(const CanBusConfig& config, const MasterWorkspace& ws) noexcept {
  std::uint64_t lost = 0;
  for (std::size_t j = 0; j < config.nodes; ++j) {
    const std::uint64_t got = ws.nodes[j].tpdo_received;
    if (ws.counters.sync_sent > got) lost += ws.counters.sync_sent - got;
  }
  return lost;
}

double measured_position(const CanBusConfig& config, const MasterWorkspace& ws, std::size_t j) noexcept {
  return cia402::to_radians(config.drives[j].scaling, ws.nodes[j].position_counts);
}

std::uint32_t frame_bits(int payload) noexcept {
  // SOF..CRC = 34 + 8n bits are stuffed (worst case one stuff bit per 4 after the first), then CRC delimiter,
  // ACK, EOF (10 bits) and the 3-bit intermission.
  const std::uint32_t stuffed = 34u + 8u * static_cast<std::uint32_t>(payload);
  return stuffed + (stuffed - 1u) / 4u + 13u;
}

std::uint32_t cycle_bits_on_wire(std::size_t nodes) noexcept {
  return static_cast<std::uint32_t>(nodes) * (frame_bits(6) + frame_bits(6)) + frame_bits(1);
}

}  // namespace arkin::hal
