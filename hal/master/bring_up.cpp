#include "hal/master/bring_up.hpp"

#include <cstdio>
#include <ctime>

#include "hal/cia402/drive_state.hpp"

namespace arkin::hal {

namespace {

using canopen::SdoAddress;
using canopen::SdoMessage;

std::string hex(std::uint32_t v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%0*X", digits, v);
  return buf;
}
std::string where(SdoAddress at) {
  return hex(at.index, 4) + ":" + hex(at.sub, 2).substr(2);
}

// The interpolation period 0x60C2 as (value, 10^index s): ms when it fits, else 100 us units.
void interpolation_period(std::int64_t period_ns, std::uint8_t& value, std::int8_t& index) {
  if (period_ns % 1'000'000 == 0 && period_ns / 1'000'000 <= 255) {
    value = static_cast<std::uint8_t>(period_ns / 1'000'000);
    index = -3;
  } else {
    const std::int64_t units = period_ns / 100'000;
    value = static_cast<std::uint8_t>(units > 255 ? 255 : units);
    index = -4;
  }
}

// Receives and routes frames until `done` or the deadline; true when done.
template <typename Done>
bool pump_until(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, StartupWaiter& waiter,
                std::int64_t timeout_ns, Done done) {
  const std::int64_t deadline = waiter.now_ns() + timeout_ns;
  while (true) {
    CanFrame f;
    while (bus.receive(f)) master_handle_frame(config, ws, f, waiter.now_ns());
    if (done()) return true;
    if (waiter.now_ns() >= deadline) return false;
    waiter.wait(1'000'000);
  }
}

}  // namespace

std::int64_t PeerStepWaiter::now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

void PeerStepWaiter::wait(std::int64_t max_ns) {
  // The peer answers only when stepped: step it every 200 us of the wait.
  const timespec ts{0, max_ns < 200'000 ? static_cast<long>(max_ns > 0 ? max_ns : 0) : 200'000L};
  nanosleep(&ts, nullptr);
  if (peer_) peer_(now_ns());
}

std::int64_t TransportWaiter::now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

Status send_nmt(CanTransport& bus, canopen::NmtCommand command, int node) noexcept {
  CanFrame f;
  f.id = canopen::kNmt;
  f.len = 2;
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = static_cast<std::uint8_t>(node);
  return bus.send(f);
}

std::string SdoClient::transfer(int node, const CanFrame& request, SdoAddress at, bool upload, std::uint32_t& value,
                                const std::string& what) {
  last_abort_ = 0;
  ws_.sdo_node = node;
  ws_.sdo_reply_ready = false;
  const Status sent = bus_.send(request);
  if (!sent) return "node " + std::to_string(node) + ": " + what + ": send failed: " + sent.message();
  const bool replied =
      pump_until(config_, ws_, bus_, waiter_, config_.sdo_timeout_ns, [&] { return ws_.sdo_reply_ready; });
  ws_.sdo_node = 0;
  if (!replied) {
    last_abort_ = canopen::kAbortTimeout;
    // Tell the server the transfer is over, as CiA 301 asks of a client that gives up.
    (void)bus_.send(canopen::sdo_abort(canopen::sdo_rx_id(node), at, canopen::kAbortTimeout));
    return "node " + std::to_string(node) + ": " + what + ": no SDO reply within " +
           std::to_string(config_.sdo_timeout_ns / 1'000'000) + " ms";
  }
  const SdoMessage& m = ws_.sdo_reply;
  if (m.kind == SdoMessage::Kind::kAbort) {
    last_abort_ = m.value;
    return "node " + std::to_string(node) + ": " + what + ": aborted " + hex(m.value, 8) + " (" +
           canopen::describe_sdo_abort(m.value) + ")";
  }
  const SdoMessage::Kind expected = upload ? SdoMessage::Kind::kUploadResponse : SdoMessage::Kind::kDownloadResponse;
  if (m.kind != expected || !(m.at == at)) {
    return "node " + std::to_string(node) + ": " + what + ": unexpected SDO reply for " + where(m.at);
  }
  if (upload) value = m.value;
  return {};
}

std::string SdoClient::download(int node, SdoAddress at, std::uint32_t value, int size) {
  std::uint32_t unused = 0;
  return transfer(node, canopen::sdo_download_request(node, at, value, size), at, false, unused,
                  "SDO write " + where(at) + " = " + hex(value, 2 * size));
}

std::string SdoClient::upload(int node, SdoAddress at, std::uint32_t& value) {
  return transfer(node, canopen::sdo_upload_request(node, at), at, true, value, "SDO read " + where(at));
}

BringUpResult bring_up(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, StartupWaiter& waiter) {
  BringUpResult r;
  if (const std::string bad = validate(config); !bad.empty()) {
    r.error = "CAN configuration: " + bad;
    return r;
  }
  master_reset(config, ws);
  auto fail = [&](std::string message) {
    r.error = std::move(message);
    return r;
  };

  // NMT: every node resets its communication and announces itself with a boot-up message.
  CanFrame stale;
  while (bus.receive(stale)) {
  }
  if (!send_nmt(bus, canopen::NmtCommand::kResetCommunication, 0)) return fail("NMT reset communication: send failed");
  r.log.push_back("NMT reset communication (all nodes)");
  const auto all_booted = [&] {
    for (std::size_t j = 0; j < config.nodes; ++j) {
      if (!ws.nodes[j].booted) return false;
    }
    return true;
  };
  if (!pump_until(config, ws, bus, waiter, config.boot_timeout_ns, all_booted)) {
    std::string missing;
    for (std::size_t j = 0; j < config.nodes; ++j) {
      if (!ws.nodes[j].booted) missing += " " + std::to_string(config.drives[j].node_id);
    }
    return fail("no boot-up message within " + std::to_string(config.boot_timeout_ns / 1'000'000) +
                " ms from node(s):" + missing + " (is the arm running on this interface?)");
  }
  r.log.push_back("boot-up from all " + std::to_string(config.nodes) + " nodes");

  SdoClient sdo(config, ws, bus, waiter);
  std::uint8_t ip_value = 0;
  std::int8_t ip_index = 0;
  interpolation_period(config.gate.period_ns, ip_value, ip_index);
  for (std::size_t j = 0; j < config.nodes; ++j) {
    const int node = config.drives[j].node_id;
    std::uint32_t device_type = 0, vendor = 0, product = 0;
    if (auto e = sdo.upload(node, {0x1000, 0}, device_type); !e.empty()) return fail(e);
    if ((device_type & 0xFFFF) != 402) {
      return fail("node " + std::to_string(node) + ": device type 0x1000 = " + hex(device_type, 8) +
                  " is not a CiA 402 drive");
    }
    if (auto e = sdo.upload(node, {0x1018, 1}, vendor); !e.empty()) return fail(e);
    if (auto e = sdo.upload(node, {0x1018, 2}, product); !e.empty()) return fail(e);
    r.log.push_back("node " + std::to_string(node) + ": identity vendor " + hex(vendor, 8) + " product " +
                    hex(product, 8));
    struct Write {
      SdoAddress at;
      std::uint32_t value;
      int size;
    };
    const std::uint32_t rpdo = canopen::rpdo1_id(node), tpdo = canopen::tpdo1_id(node);
    const Write writes[] = {
        {{0x1017, 0}, config.drive_heartbeat_ms, 2},
        {{0x1016, 1}, (static_cast<std::uint32_t>(config.master_node_id) << 16) | config.drive_master_timeout_ms, 4},
        {{0x1400, 1}, 0x80000000u | rpdo, 4},  // disable RPDO1 while mapping
        {{0x1400, 2}, 1, 1},                   // synchronous: applied at every SYNC
        {{0x1600, 0}, 0, 1},
        {{0x1600, 1}, 0x60400010, 4},  // controlword, 16 bit
        {{0x1600, 2}, 0x607A0020, 4},  // target position, 32 bit
        {{0x1600, 0}, 2, 1},
        {{0x1400, 1}, rpdo, 4},
        {{0x1800, 1}, 0x80000000u | tpdo, 4},
        {{0x1800, 2}, 1, 1},  // synchronous: sent after every SYNC
        {{0x1A00, 0}, 0, 1},
        {{0x1A00, 1}, 0x60410010, 4},  // statusword
        {{0x1A00, 2}, 0x60640020, 4},  // position actual value
        {{0x1A00, 0}, 2, 1},
        {{0x1800, 1}, tpdo, 4},
        {{cia402::kInterpolationPeriod, 1}, ip_value, 1},
        {{cia402::kInterpolationPeriod, 2}, static_cast<std::uint8_t>(ip_index), 1},
        {{cia402::kModesOfOperation, 0}, static_cast<std::uint8_t>(cia402::kModeCyclicSynchronousPosition), 1},
    };
    for (const Write& w : writes) {
      if (auto e = sdo.download(node, w.at, w.value, w.size); !e.empty()) return fail(e);
    }
    std::uint32_t mode = 0;
    if (auto e = sdo.upload(node, {cia402::kModesOfOperationDisplay, 0}, mode); !e.empty()) return fail(e);
    if (static_cast<std::int8_t>(mode) != cia402::kModeCyclicSynchronousPosition) {
      return fail("node " + std::to_string(node) + ": 0x6061 modes of operation display = " +
                  std::to_string(static_cast<std::int8_t>(mode)) + ", expected 8 (cyclic synchronous position)");
    }
    r.log.push_back("node " + std::to_string(node) + ": PDOs mapped, heartbeat " +
                    std::to_string(config.drive_heartbeat_ms) + " ms, CSP mode confirmed");
  }

  if (!send_nmt(bus, canopen::NmtCommand::kStart, 0)) return fail("NMT start: send failed");
  r.log.push_back("NMT start (all nodes)");
  const auto all_operational = [&] {
    for (std::size_t j = 0; j < config.nodes; ++j) {
      if (ws.nodes[j].nmt != canopen::NmtState::kOperational) return false;
    }
    return true;
  };
  if (!pump_until(config, ws, bus, waiter, config.heartbeat_timeout_ns * 2, all_operational)) {
    return fail("nodes did not report operational in their heartbeat after NMT start");
  }

  for (std::size_t j = 0; j < config.nodes; ++j) {
    const int node = config.drives[j].node_id;
    std::uint32_t sw = 0;
    if (auto e = sdo.upload(node, {cia402::kStatusword, 0}, sw); !e.empty()) return fail(e);
    for (int step = 0; step < 8; ++step) {
      const cia402::DriveState state = cia402::decode_statusword(static_cast<std::uint16_t>(sw));
      if (state == cia402::DriveState::kOperationEnabled) break;
      const std::uint16_t cw = cia402::next_command_to_enable(state);
      if (cw == 0xFFFF) {
        return fail("node " + std::to_string(node) + ": drive stuck in state " + cia402::to_string(state) +
                    " (statusword " + hex(sw, 4) + ")");
      }
      if (state == cia402::DriveState::kSwitchedOn) {
        // The first target the drive follows is where it stands.
        std::uint32_t actual = 0;
        if (auto e = sdo.upload(node, {cia402::kPositionActual, 0}, actual); !e.empty()) return fail(e);
        if (auto e = sdo.download(node, {cia402::kTargetPosition, 0}, actual, 4); !e.empty()) return fail(e);
      }
      if (auto e = sdo.download(node, {cia402::kControlword, 0}, cw, 2); !e.empty()) return fail(e);
      if (auto e = sdo.upload(node, {cia402::kStatusword, 0}, sw); !e.empty()) return fail(e);
      r.log.push_back("node " + std::to_string(node) + ": controlword " + hex(cw, 4) + " -> " +
                      cia402::to_string(cia402::decode_statusword(static_cast<std::uint16_t>(sw))));
    }
    if (cia402::decode_statusword(static_cast<std::uint16_t>(sw)) != cia402::DriveState::kOperationEnabled) {
      return fail("node " + std::to_string(node) + ": not operation enabled after the CiA 402 sequence (statusword " +
                  hex(sw, 4) + ")");
    }
    std::uint32_t actual = 0;
    if (auto e = sdo.upload(node, {cia402::kPositionActual, 0}, actual); !e.empty()) return fail(e);
    ws.nodes[j].statusword = static_cast<std::uint16_t>(sw);
    ws.nodes[j].position_counts = static_cast<std::int32_t>(actual);
    ws.nodes[j].position_valid = true;
  }
  JointArray measured{};
  for (std::size_t j = 0; j < config.nodes; ++j) measured[j] = measured_position(config, ws, j);
  gate_reset(config.gate, ws.gate, measured);
  ws.gated = ws.gate.position;
  ws.counters = MasterCounters{};
  for (std::size_t j = 0; j < config.nodes; ++j) ws.nodes[j].tpdo_received = 0;
  ws.streaming = true;
  for (std::size_t j = 0; j < config.nodes; ++j) ws.nodes[j].last_heartbeat_ns = waiter.now_ns();
  r.log.push_back("all drives operation enabled; streaming");
  r.ok = true;
  return r;
}

}  // namespace arkin::hal
