#include "hal/master/bring_up.hpp"

#include <algorithm>
#include <array>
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

std::string ms(std::int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f ms", static_cast<double>(ns) * 1e-6);
  return buf;
}

std::string node_name(int node) {
  return "node " + std::to_string(node);
}

void send_master_heartbeat_if_due(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus,
                                  std::int64_t now_ns) {
  if (now_ns < ws.next_heartbeat_ns) return;
  CanFrame hb;
  hb.id = canopen::heartbeat_id(config.master_node_id);
  hb.len = 1;
  hb.data[0] = static_cast<std::uint8_t>(canopen::NmtState::kOperational);
  if (bus.send(hb)) {
    ++ws.counters.heartbeats_sent;
    ws.next_heartbeat_ns = now_ns + std::int64_t{config.master_heartbeat_ms} * 1'000'000;
  }
}

}  // namespace

bool pump_until(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, StartupWaiter& waiter,
                std::int64_t timeout_ns, const std::function<bool()>& done) {
  const std::int64_t deadline = waiter.now_ns() + timeout_ns;
  while (true) {
    CanFrame f;
    while (bus.receive(f)) master_handle_frame(config, ws, f, waiter.now_ns());
    const std::int64_t now = waiter.now_ns();
    send_master_heartbeat_if_due(config, ws, bus, now);
    if (done()) return true;
    if (now >= deadline) return false;
    waiter.wait(std::min<std::int64_t>(1'000'000, deadline - now));
  }
}

void await_late_tpdos(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, StartupWaiter& waiter) {
  std::uint64_t lost = tpdo_lost(config, ws);
  std::int64_t last_arrival = waiter.now_ns();
  (void)pump_until(config, ws, bus, waiter, 2'000'000'000, [&] {
    const std::uint64_t now_lost = tpdo_lost(config, ws);
    if (now_lost < lost) {
      lost = now_lost;
      last_arrival = waiter.now_ns();
    }
    return lost == 0 || waiter.now_ns() - last_arrival > 200'000'000;
  });
}

std::unique_ptr<StartupWaiter> make_startup_waiter(std::int64_t simulated_now_ns,
                                                   const std::function<void(std::int64_t)>& peer, CanTransport& bus) {
  if (simulated_now_ns >= 0) return std::make_unique<SteppedWaiter>(simulated_now_ns, 1'000'000, peer);
  if (peer) return std::make_unique<PeerStepWaiter>(peer);
  return std::make_unique<TransportWaiter>(bus);
}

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
  bool replied = false;
  // A drive busy for longer than the timeout answers late: ask once more before giving up (every object the
  // master reads or writes takes a repeated request). The late answer to the first request is then either this
  // one's (the same object) or, arriving during a later transfer, counted stale and ignored (master_handle_frame).
  for (int attempt = 0; attempt <= config_.sdo_retries && !replied; ++attempt) {
    ws_.sdo_node = node;
    ws_.sdo_at = at;
    ws_.sdo_upload = upload;
    ws_.sdo_reply_ready = false;
    const Status sent = bus_.send(request);
    if (!sent) {
      ws_.sdo_node = 0;
      return "node " + std::to_string(node) + ": " + what + ": send failed: " + sent.message();
    }
    replied = pump_until(config_, ws_, bus_, waiter_, config_.sdo_timeout_ns, [&] { return ws_.sdo_reply_ready; });
    ws_.sdo_node = 0;
    // Tell the server the transfer is over, as CiA 301 asks of a client that gives up.
    if (!replied) (void)bus_.send(canopen::sdo_abort(canopen::sdo_rx_id(node), at, canopen::kAbortTimeout));
  }
  if (!replied) {
    last_abort_ = canopen::kAbortTimeout;
    return "node " + std::to_string(node) + ": " + what + ": no SDO reply within " +
           std::to_string(config_.sdo_timeout_ns / 1'000'000) + " ms" +
           (config_.sdo_retries > 0 ? ", " + std::to_string(config_.sdo_retries + 1) + " times" : "");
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

namespace {

constexpr int kMaxEnableSteps = 8;  // fault -> switch on disabled -> ready -> switched on -> enabled, with room

// One PDO as the master wants it: its communication object, mapping object, COB-ID and entries.
struct PdoPlan {
  const char* name;  // "RPDO1"
  std::uint16_t comm, map;
  std::uint32_t cob_id;
  std::array<std::uint32_t, 2> entries;
  const char* entries_meaning;
  bool writable;
};

std::string entry_list(const std::uint32_t* entries, std::size_t count) {
  std::string s;
  for (std::size_t i = 0; i < count; ++i) s += (i ? " " : "") + hex(entries[i], 8);
  return count == 0 ? "nothing" : s;
}

// The bring-up of one bus, step by step; every step returns an error string (empty: done).
class BringUp {
 public:
  BringUp(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, StartupWaiter& waiter, BringUpResult& r)
      : config_(config), ws_(ws), bus_(bus), waiter_(waiter), r_(r), sdo_(config, ws, bus, waiter) {}

  std::string run() {
    if (auto e = find_nodes(); !e.empty()) return e;
    r_.timing.resize(config_.nodes);
    for (std::size_t j = 0; j < config_.nodes; ++j) {
      const std::int64_t t0 = waiter_.now_ns();
      r_.timing[j].node = config_.drives[j].node_id;
      if (auto e = configure(j); !e.empty()) return e;
      r_.timing[j].configure_ns = waiter_.now_ns() - t0;
    }
    if (auto e = start_nodes(); !e.empty()) return e;
    for (std::size_t j = 0; j < config_.nodes; ++j) {
      const std::int64_t t0 = waiter_.now_ns();
      if (auto e = enable(j); !e.empty()) return e;
      r_.timing[j].enable_ns = waiter_.now_ns() - t0;
      r_.log.push_back(node_name(config_.drives[j].node_id) + ": brought up in " +
                       ms(r_.timing[j].configure_ns + r_.timing[j].enable_ns) + " (configured " +
                       ms(r_.timing[j].configure_ns) + ", enabled " + ms(r_.timing[j].enable_ns) + ")");
    }
    return {};
  }

 private:
  void warn(std::string line) {
    r_.log.push_back("warning: " + line);
    r_.warnings.push_back(std::move(line));
  }
  void idle(std::int64_t ns) {
    (void)pump_until(config_, ws_, bus_, waiter_, ns, [] { return false; });
  }

  // NMT reset communication, then every node found: its boot-up message, or (for a drive that sends none,
  // or sent it before we listened) an answer to an SDO read of 0x1000.
  std::string find_nodes() {
    CanFrame stale;
    while (bus_.receive(stale)) {
    }
    for (std::size_t j = 0; j < config_.nodes; ++j) {
      if (!send_nmt(bus_, canopen::NmtCommand::kResetCommunication, config_.drives[j].node_id)) {
        return "NMT reset communication: send failed";
      }
    }
    r_.log.push_back("NMT reset communication (each node)");
    const std::int64_t deadline = waiter_.now_ns() + config_.boot_timeout_ns;
    // Found: its boot-up message, or any heartbeat since the reset (a drive whose boot-up went out before the
    // master listened, or that sends none but produces heartbeats from power-on).
    const auto all_booted = [&] {
      for (std::size_t j = 0; j < config_.nodes; ++j) {
        if (!ws_.nodes[j].booted && !ws_.nodes[j].heartbeat_seen) return false;
      }
      return true;
    };
    if (pump_until(config_, ws_, bus_, waiter_, std::min(config_.boot_grace_ns, config_.boot_timeout_ns), all_booted)) {
      bool all_boot_ups = true;
      for (std::size_t j = 0; j < config_.nodes; ++j) all_boot_ups = all_boot_ups && ws_.nodes[j].booted;
      if (all_boot_ups) {
        r_.log.push_back("boot-up from all " + std::to_string(config_.nodes) + " nodes");
        return {};
      }
    }
    std::string missing;
    for (std::size_t j = 0; j < config_.nodes; ++j) {
      NodeRuntime& n = ws_.nodes[j];
      if (!n.booted && n.heartbeat_seen) {
        n.booted = true;
        warn(node_name(n.id) + ": no boot-up message; found by its heartbeat");
      }
      while (!n.booted && waiter_.now_ns() < deadline) {
        std::uint32_t device_type = 0;
        const std::string e = sdo_.upload(n.id, {0x1000, 0}, device_type);
        if (e.empty() || sdo_.last_abort() != canopen::kAbortTimeout) {
          n.booted = true;  // it answers: present, whatever it said
          warn(node_name(n.id) + ": no boot-up message; found by an SDO read of 0x1000");
        }
      }
      if (!n.booted) missing += " " + std::to_string(n.id);
    }
    if (!missing.empty()) {
      return "no boot-up message and no SDO answer within " + std::to_string(config_.boot_timeout_ns / 1'000'000) +
             " ms from node(s):" + missing + " (is the arm running on this interface?)";
    }
    return {};
  }

  // Writes an optional object; absent (per EDS or abort) -> `absent` set, no error.
  std::string write_optional(int node, canopen::SdoAddress at, std::uint32_t value, int size, bool& absent) {
    absent = false;
    std::string e = sdo_.download(node, at, value, size);
    if (!e.empty() && sdo_.last_was_absent()) {
      absent = true;
      return {};
    }
    return e;
  }

  std::string configure(std::size_t j) {
    const DriveConfig& d = config_.drives[j];
    NodeRuntime& n = ws_.nodes[j];
    const int node = d.node_id;
    std::uint32_t device_type = 0, vendor = 0, product = 0;
    if (auto e = sdo_.upload(node, {0x1000, 0}, device_type); !e.empty()) return e;
    if ((device_type & 0xFFFF) != 402) {
      return node_name(node) + ": device type 0x1000 = " + hex(device_type, 8) + " is not a CiA 402 drive";
    }
    if (auto e = sdo_.upload(node, {0x1018, 1}, vendor); !e.empty()) return e;
    if (d.objects.product_code) {
      if (auto e = sdo_.upload(node, {0x1018, 2}, product); !e.empty() && !sdo_.last_was_absent()) return e;
    }
    r_.log.push_back(node_name(node) + ": identity vendor " + hex(vendor, 8) + " product " + hex(product, 8));

    bool absent = !d.objects.producer_heartbeat;
    if (!absent) {
      if (auto e = write_optional(node, {0x1017, 0}, config_.drive_heartbeat_ms, 2, absent); !e.empty()) return e;
    }
    n.producer_configured = !absent;
    if (absent) warn(node_name(node) + ": no producer heartbeat (0x1017): supervised by its TPDOs only");
    absent = !d.objects.consumer_heartbeat;
    if (!absent) {
      const std::uint32_t consumer =
          (static_cast<std::uint32_t>(config_.master_node_id) << 16) | config_.drive_master_timeout_ms;
      if (auto e = write_optional(node, {0x1016, 1}, consumer, 4, absent); !e.empty()) return e;
    }
    n.consumer_configured = !absent;
    if (absent) {
      warn(node_name(node) + ": no heartbeat consumer (0x1016): it will not stop by itself if the master goes silent");
    }

    const std::uint32_t rpdo = canopen::rpdo1_id(node), tpdo = canopen::tpdo1_id(node);
    const PdoPlan plans[] = {
        {"RPDO1",
         0x1400,
         0x1600,
         rpdo,
         {0x60400010, 0x607A0020},
         "controlword, target position",
         d.objects.rpdo_mapping_writable},
        {"TPDO1",
         0x1800,
         0x1A00,
         tpdo,
         {0x60410010, 0x60640020},
         "statusword, position actual",
         d.objects.tpdo_mapping_writable},
    };
    for (const PdoPlan& p : plans) {
      if (auto e = map_pdo(node, p); !e.empty()) return e;
    }

    absent = !d.objects.interpolation_period;
    if (!absent) {
      std::uint8_t ip_value = 0;
      std::int8_t ip_index = 0;
      interpolation_period(config_.gate.period_ns, ip_value, ip_index);
      if (auto e = write_optional(node, {cia402::kInterpolationPeriod, 1}, ip_value, 1, absent); !e.empty()) return e;
      if (!absent) {
        if (auto e = sdo_.download(node, {cia402::kInterpolationPeriod, 2}, static_cast<std::uint8_t>(ip_index), 1);
            !e.empty()) {
          return e;
        }
      }
    }
    if (absent) {
      warn(node_name(node) + ": no interpolation period (0x60C2): the drive must be set to the SYNC period (" +
           ms(config_.gate.period_ns) + ") by other means");
    }
    if (d.objects.supported_modes) {
      std::uint32_t modes = 0;
      if (auto e = sdo_.upload(node, {0x6502, 0}, modes); e.empty()) {
        if (!(modes & (1u << 7))) {
          return node_name(node) + ": supported drive modes 0x6502 = " + hex(modes, 8) +
                 " lacks cyclic synchronous position (bit 7)";
        }
      } else if (!sdo_.last_was_absent()) {
        return e;
      }
    }
    if (auto e = sdo_.download(node, {cia402::kModesOfOperation, 0},
                               static_cast<std::uint8_t>(cia402::kModeCyclicSynchronousPosition), 1);
        !e.empty()) {
      return e;
    }
    // 0x6061 may follow 0x6060 one or more cycles later: poll it against the transition deadline.
    std::uint32_t mode = 0;
    const std::int64_t deadline = waiter_.now_ns() + config_.transition_timeout_ns;
    while (true) {
      if (auto e = sdo_.upload(node, {cia402::kModesOfOperationDisplay, 0}, mode); !e.empty()) return e;
      if (static_cast<std::int8_t>(mode) == cia402::kModeCyclicSynchronousPosition) break;
      if (waiter_.now_ns() >= deadline) {
        return node_name(node) +
               ": 0x6061 modes of operation display = " + std::to_string(static_cast<std::int8_t>(mode)) + " " +
               ms(config_.transition_timeout_ns) + " after 0x6060 = 8, expected 8 (cyclic synchronous position)";
      }
      idle(config_.poll_interval_ns);
    }
    r_.log.push_back(
        node_name(node) + ": PDOs mapped, heartbeat " +
        (n.producer_configured ? std::to_string(config_.drive_heartbeat_ms) + " ms" : std::string("none")) +
        ", CSP mode confirmed");
    return {};
  }

  // Reads the PDO's COB-ID, transmission type and mapping, and writes only what differs, in the order CiA 301
  // asks (a mapping changes only while the PDO is disabled and its count is 0). A fixed mapping that matches
  // is accepted; one that does not is an error naming both.
  std::string map_pdo(int node, const PdoPlan& p) {
    std::uint32_t cob = 0, type = 0, count = 0;
    if (auto e = sdo_.upload(node, {p.comm, 1}, cob); !e.empty()) return e;
    if (auto e = sdo_.upload(node, {p.comm, 2}, type); !e.empty()) return e;
    if (auto e = sdo_.upload(node, {p.map, 0}, count); !e.empty()) return e;
    std::array<std::uint32_t, 8> have{};
    const std::size_t n_have = std::min<std::size_t>(count, have.size());
    for (std::size_t s = 0; s < n_have; ++s) {
      if (auto e = sdo_.upload(node, {p.map, static_cast<std::uint8_t>(s + 1)}, have[s]); !e.empty()) return e;
    }
    const bool map_ok = count == p.entries.size() && have[0] == p.entries[0] && have[1] == p.entries[1];
    const bool cob_ok = !(cob & 0x80000000u) && (cob & 0x7FF) == p.cob_id;
    const bool type_ok = type == 1;
    const std::string fixed = node_name(node) + ": " + p.name + " mapping " + hex(p.map, 4) +
                              " is fixed (read-only) and maps " + entry_list(have.data(), n_have) + "; arkin needs " +
                              entry_list(p.entries.data(), p.entries.size()) + " (" + p.entries_meaning + ")";
    if (map_ok && cob_ok && type_ok) {
      r_.log.push_back(node_name(node) + ": " + p.name + " already mapped as needed");
      return {};
    }
    const auto write = [&](canopen::SdoAddress at, std::uint32_t value, int size) -> std::string {
      std::string e = sdo_.download(node, at, value, size);
      if (!e.empty() && sdo_.last_abort() == canopen::kAbortReadOnly && (at.index == p.map || !map_ok)) return fixed;
      return e;
    };
    if (!map_ok) {
      if (!p.writable) return fixed;
      const struct {
        canopen::SdoAddress at;
        std::uint32_t value;
        int size;
      } steps[] = {
          {{p.comm, 1}, 0x80000000u | p.cob_id, 4},  // disabled while mapping
          {{p.comm, 2}, 1, 1},                       // synchronous: every SYNC
          {{p.map, 0}, 0, 1},
          {{p.map, 1}, p.entries[0], 4},
          {{p.map, 2}, p.entries[1], 4},
          {{p.map, 0}, static_cast<std::uint32_t>(p.entries.size()), 1},
          {{p.comm, 1}, p.cob_id, 4},
      };
      for (const auto& step : steps) {
        if (auto e = write(step.at, step.value, step.size); !e.empty()) return e;
      }
      return {};
    }
    if (!type_ok) {
      std::string e = write({p.comm, 2}, 1, 1);
      if (!e.empty() && sdo_.last_abort() == canopen::kAbortDeviceState) {
        // Some drives change the type only while the PDO is disabled.
        if (e = write({p.comm, 1}, 0x80000000u | p.cob_id, 4); e.empty()) e = write({p.comm, 2}, 1, 1);
        if (e.empty()) e = write({p.comm, 1}, p.cob_id, 4);
      }
      if (!e.empty()) return e;
    }
    if (!cob_ok) {
      if (auto e = write({p.comm, 1}, p.cob_id, 4); !e.empty()) return e;
    }
    return {};
  }

  std::string start_nodes() {
    for (std::size_t j = 0; j < config_.nodes; ++j) {
      if (!send_nmt(bus_, canopen::NmtCommand::kStart, config_.drives[j].node_id)) return "NMT start: send failed";
      ws_.nodes[j].commanded = true;
    }
    r_.log.push_back("NMT start (each node)");
    const auto all_operational = [&] {
      for (std::size_t j = 0; j < config_.nodes; ++j) {
        const NodeRuntime& n = ws_.nodes[j];
        if (n.producer_configured && n.nmt != canopen::NmtState::kOperational) return false;
      }
      return true;
    };
    if (!pump_until(config_, ws_, bus_, waiter_, config_.heartbeat_timeout_ns * 2, all_operational)) {
      std::string late;
      for (std::size_t j = 0; j < config_.nodes; ++j) {
        const NodeRuntime& n = ws_.nodes[j];
        if (n.producer_configured && n.nmt != canopen::NmtState::kOperational) late += " " + std::to_string(n.id);
      }
      return "node(s)" + late + " did not report operational in their heartbeat after NMT start";
    }
    return {};
  }

  // Polls the statusword until the drive leaves `from` or the transition deadline passes.
  std::string await_transition(int node, cia402::DriveState from, std::uint32_t& sw, const std::string& after) {
    const std::int64_t deadline = waiter_.now_ns() + config_.transition_timeout_ns;
    while (true) {
      if (auto e = sdo_.upload(node, {cia402::kStatusword, 0}, sw); !e.empty()) return e;
      if (cia402::decode_statusword(static_cast<std::uint16_t>(sw)) != from) return {};
      if (waiter_.now_ns() >= deadline) {
        return node_name(node) + ": still " + cia402::to_string(from) + " " + ms(config_.transition_timeout_ns) +
               " after " + after + " (statusword " + hex(sw, 4) + ")";
      }
      idle(config_.poll_interval_ns);
    }
  }

  std::string enable(std::size_t j) {
    const int node = config_.drives[j].node_id;
    NodeRuntime& n = ws_.nodes[j];
    std::uint32_t sw = 0;
    if (auto e = sdo_.upload(node, {cia402::kStatusword, 0}, sw); !e.empty()) return e;
    for (int step = 0; step < kMaxEnableSteps; ++step) {
      const cia402::DriveState state = cia402::decode_statusword(static_cast<std::uint16_t>(sw));
      if (state == cia402::DriveState::kOperationEnabled) break;
      const std::uint16_t cw = cia402::next_command_to_enable(state);
      if (cw == 0xFFFF) {
        // Not ready to switch on, fault reaction active: the drive leaves them by itself.
        if (auto e = await_transition(node, state, sw, "waiting"); !e.empty()) return e;
        continue;
      }
      if (state == cia402::DriveState::kSwitchedOn) {
        // The first target the drive follows is where it stands.
        std::uint32_t actual = 0;
        if (auto e = sdo_.upload(node, {cia402::kPositionActual, 0}, actual); !e.empty()) return e;
        if (auto e = sdo_.download(node, {cia402::kTargetPosition, 0}, actual, 4); !e.empty()) return e;
      }
      n.commanded = true;
      if (auto e = sdo_.download(node, {cia402::kControlword, 0}, cw, 2); !e.empty()) return e;
      if (auto e = await_transition(node, state, sw, "controlword " + hex(cw, 4)); !e.empty()) return e;
      r_.log.push_back(node_name(node) + ": controlword " + hex(cw, 4) + " -> " +
                       cia402::to_string(cia402::decode_statusword(static_cast<std::uint16_t>(sw))));
    }
    if (cia402::decode_statusword(static_cast<std::uint16_t>(sw)) != cia402::DriveState::kOperationEnabled) {
      return node_name(node) + ": not operation enabled after the CiA 402 sequence (statusword " + hex(sw, 4) + ")";
    }
    std::uint32_t actual = 0;
    if (auto e = sdo_.upload(node, {cia402::kPositionActual, 0}, actual); !e.empty()) return e;
    n.statusword = static_cast<std::uint16_t>(sw);
    n.position_counts = static_cast<std::int32_t>(actual);
    n.position_valid = true;
    return {};
  }

  const CanBusConfig& config_;
  MasterWorkspace& ws_;
  CanTransport& bus_;
  StartupWaiter& waiter_;
  BringUpResult& r_;
  SdoClient sdo_;
};

}  // namespace

BringUpResult bring_up(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, StartupWaiter& waiter) {
  BringUpResult r;
  if (const std::string bad = validate(config); !bad.empty()) {
    r.error = "CAN configuration: " + bad;
    return r;
  }
  master_reset(config, ws);
  if (std::string e = BringUp(config, ws, bus, waiter, r).run(); !e.empty()) {
    r.error = std::move(e);
    // Nothing the failed attempt started may stay enabled, or watch a master that is about to go silent.
    r.shut_down = shut_down(config, ws, bus, waiter);
    return r;
  }
  JointArray measured{};
  for (std::size_t j = 0; j < config.nodes; ++j) measured[j] = measured_position(config, ws, j);
  gate_reset(config.gate, ws.gate, measured);
  ws.gated = ws.gate.position;
  const std::uint64_t heartbeats = ws.counters.heartbeats_sent;
  ws.counters = MasterCounters{};
  ws.counters.heartbeats_sent = heartbeats;
  for (std::size_t j = 0; j < config.nodes; ++j) ws.nodes[j].tpdo_received = 0;
  ws.streaming = true;
  for (std::size_t j = 0; j < config.nodes; ++j) ws.nodes[j].last_heartbeat_ns = waiter.now_ns();
  r.log.push_back("all drives operation enabled; streaming");
  r.ok = true;
  return r;
}

ShutDownResult shut_down(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, StartupWaiter& waiter) {
  ShutDownResult out;
  ws.streaming = false;  // the drives are being left: their silence is no longer a fault
  SdoClient sdo(config, ws, bus, waiter);
  for (std::size_t j = 0; j < config.nodes; ++j) {
    NodeRuntime& n = ws.nodes[j];
    if (!n.commanded && !n.consumer_configured) continue;
    std::string line = node_name(n.id) + ":";
    bool confirmed = true;
    if (n.heartbeat_lost) {
      // Gone (its heartbeat timed out): no SDO would be answered; it quick-stopped on the master's silence, or
      // will when the master goes. Tell it to leave operational in case it is only deaf to heartbeats.
      const bool sent = static_cast<bool>(send_nmt(bus, canopen::NmtCommand::kEnterPreOperational, n.id));
      out.log.push_back(line + " silent (heartbeat lost), not confirmed; NMT pre-operational" +
                        (sent ? "" : ": send failed"));
      n.commanded = n.consumer_configured = false;
      out.ok = false;
      continue;
    }
    if (n.commanded) {
      std::uint32_t sw = 0;
      std::string e = sdo.upload(n.id, {cia402::kStatusword, 0}, sw);
      cia402::DriveState state = cia402::decode_statusword(static_cast<std::uint16_t>(sw));
      using cia402::DriveState;
      const bool powered = state == DriveState::kOperationEnabled || state == DriveState::kSwitchedOn ||
                           state == DriveState::kQuickStopActive;
      if (e.empty() && powered) {
        const std::uint16_t cw =
            state == DriveState::kQuickStopActive ? cia402::kCmdDisableVoltage : cia402::kCmdShutdown;
        e = sdo.download(n.id, {cia402::kControlword, 0}, cw, 2);
        const std::int64_t deadline = waiter.now_ns() + config.transition_timeout_ns;
        while (e.empty()) {
          e = sdo.upload(n.id, {cia402::kStatusword, 0}, sw);
          state = cia402::decode_statusword(static_cast<std::uint16_t>(sw));
          const bool left = state != DriveState::kOperationEnabled && state != DriveState::kSwitchedOn &&
                            state != DriveState::kQuickStopActive;
          if (left || waiter.now_ns() >= deadline) break;
          (void)pump_until(config, ws, bus, waiter, config.poll_interval_ns, [] { return false; });
        }
        line += " controlword " + hex(cw, 4) + ",";
      }
      if (!e.empty()) {
        line += " " + e + ",";
        confirmed = false;
      } else {
        line += " " + std::string(cia402::to_string(state)) + ",";
        confirmed = state != DriveState::kOperationEnabled;
      }
    }
    if (n.consumer_configured && !confirmed) {
      // Its heartbeat consumer is the last safety net: once the master is silent, the drive stops itself.
      line += " heartbeat consumer left on (the drive stops when the master's heartbeat ends),";
    } else if (n.consumer_configured) {
      const std::string e = sdo.download(n.id, {0x1016, 1}, 0, 4);
      line += e.empty() ? " heartbeat consumer off," : " " + e + ",";
      n.consumer_configured = !e.empty();
    }
    const bool sent = static_cast<bool>(send_nmt(bus, canopen::NmtCommand::kEnterPreOperational, n.id));
    line += sent ? " NMT pre-operational" : " NMT pre-operational: send failed";
    n.commanded = false;
    if (!confirmed) {
      line += " (NOT confirmed out of operation enabled)";
      out.ok = false;
    }
    out.log.push_back(line);
  }
  // Let the last requests and the pre-operational heartbeats go out while the master heartbeat still runs.
  (void)pump_until(config, ws, bus, waiter, 2'000'000, [] { return false; });
  return out;
}

}  // namespace arkin::hal
