// The CANopen master's per-cycle work (CiA 301 + CiA 402 CSP), one call per SYNC period:
//   1. drain receive (bounded): TPDO1 (statusword + position actual), heartbeats, EMCY, stray SDO;
//   2. watchdogs: lost TPDOs (none since the last SYNC), heartbeat timeout, EMCY, drive fault, bus-off
//      -> the safe state (quick stop on every drive, targets decelerate), latched until a new bring-up;
//   3. the command gate (safety/command_gate.hpp) on the requested joint targets;
//   4. RPDO1 per drive (controlword + target position counts), then SYNC with counter (drives latch
//      the RPDO on SYNC), and the master heartbeat when due.
// run_can_cycle() is a free function over CanBusConfig (const) + MasterWorkspace: no heap, no locks,
// no exceptions, bounded loops. Times are CLOCK_MONOTONIC ns; angles rad.
#pragma once

#include <array>
#include <cstdint>

#include "hal/can/can_transport.hpp"
#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/sdo_protocol.hpp"
#include "hal/master/bus_config.hpp"
#include "hal/safety/command_gate.hpp"

namespace arkin::hal {

enum class SafeStopReason : std::uint8_t {
  kNone,
  kHeartbeatLost,  // a drive's heartbeat timed out
  kEmergency,      // a drive sent an EMCY with a non-zero code
  kDriveFault,     // a TPDO statusword left "operation enabled"
  kBusOff,         // the controller reported bus-off
  kSendFailed,     // the transport refused RPDO/SYNC after its retries
  kOperatorStop,   // the program was asked to stop (SIGINT / SIGTERM): quick stop, then exit
  kTpdoLost,       // a drive's TPDO was missing at CanBusConfig::lost_tpdo_limit SYNCs in a row
};
const char* to_string(SafeStopReason reason) noexcept;

struct NodeRuntime {
  int id = 0;
  canopen::NmtState nmt = canopen::NmtState::kBootUp;
  bool booted = false;  // boot-up message seen since the last NMT reset
  bool heartbeat_seen = false;
  bool heartbeat_lost = false;
  std::int64_t last_heartbeat_ns = 0;
  std::uint16_t statusword = 0;  // from the last TPDO (or SDO during bring-up)
  std::int32_t position_counts = 0;
  bool position_valid = false;
  bool tpdo_since_sync = false;
  std::uint64_t tpdo_received = 0, tpdo_late = 0;
  std::uint32_t tpdo_missing_in_row = 0;  // SYNCs in a row whose TPDO had not arrived by the next cycle
  std::uint16_t last_emcy_code = 0;
  std::uint64_t emcy_count = 0;
  // Bring-up's marks, for the safe end (shut_down): what the master changed on this drive.
  bool commanded = false;            // NMT start or a controlword went to it
  bool consumer_configured = false;  // its 0x1016:01 watches the master's heartbeat
  bool producer_configured = false;  // it sends heartbeats (0x1017 written)
};

struct MasterCounters {
  std::uint64_t cycles = 0;
  std::uint64_t frames_sent = 0, frames_received = 0;
  std::uint64_t sync_sent = 0, rpdo_sent = 0, heartbeats_sent = 0, send_failures = 0;
  std::uint64_t malformed = 0;     // a used COB-ID with the wrong length/flags
  std::uint64_t unexpected = 0;    // an identifier the master does not use (the filter should make this 0)
  std::uint64_t tpdo_late = 0;     // a drive's TPDO had not arrived when the next cycle began (per drive, per cycle)
  std::uint64_t drain_capped = 0;  // cycles that hit limits::kDrainPerCycle
  std::uint64_t sdo_stale = 0;     // an SDO reply about another object: a late answer to a request that timed out
};

struct MasterWorkspace {
  std::array<NodeRuntime, limits::kMaxNodes> nodes{};
  GateState gate;
  JointArray gated{};  // last targets sent, rad
  std::uint32_t last_gate_flags = 0;
  std::uint8_t sync_counter = 0;
  bool sync_outstanding = false;  // a SYNC went out and its TPDOs are due by the next cycle
  std::int64_t next_heartbeat_ns = 0;
  bool streaming = false;  // bring-up done: TPDO/heartbeat watchdogs armed
  SafeStopReason safe_stop = SafeStopReason::kNone;
  int safe_stop_node = 0;            // node id that caused it (0: bus)
  std::uint16_t safe_stop_code = 0;  // EMCY code / statusword
  MasterCounters counters;
  // The start-up SDO client's one outstanding transfer.
  int sdo_node = 0;
  canopen::SdoAddress sdo_at;  // the object asked about: a reply about another one is stale
  bool sdo_upload = false;     // a read (an upload response answers it) or a write (a download response)
  bool sdo_reply_ready = false;
  canopen::SdoMessage sdo_reply;
};

// Clears the workspace for `config` (node ids, counters; gate not initialised).
void master_reset(const CanBusConfig& config, MasterWorkspace& ws) noexcept;

// Routes one received frame into the workspace (used by the cycle and by bring-up).
void master_handle_frame(const CanBusConfig& config, MasterWorkspace& ws, const CanFrame& frame,
                         std::int64_t now_ns) noexcept;

// Enters the safe state (idempotent: the first reason is kept).
void master_safe_stop(MasterWorkspace& ws, SafeStopReason reason, int node, std::uint16_t code) noexcept;

struct CycleResult {
  std::uint32_t frames_sent = 0;
  std::uint32_t frames_received = 0;
  std::uint32_t gate_flags = 0;
  bool safe_stop = false;
  Status status;  // first transport error this cycle, else ok
};

// One SYNC period. `request` holds config.nodes joint targets (rad) produced at `request_stamp_ns`.
CycleResult run_can_cycle(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, const JointArray& request,
                          std::int64_t request_stamp_ns, std::int64_t now_ns) noexcept;

// TPDOs that never arrived: per drive, SYNCs sent since bring-up minus TPDOs received (call after a final
// drain). A late TPDO (see MasterCounters::tpdo_late) is not lost.
std::uint64_t tpdo_lost(const CanBusConfig& config, const MasterWorkspace& ws) noexcept;

// Joint j's measured position (rad) from its last TPDO.
double measured_position(const CanBusConfig& config, const MasterWorkspace& ws, std::size_t j) noexcept;

// Bytes on the wire per cycle (classic CAN, 11-bit ids, worst-case bit stuffing) for `nodes` drives:
// RPDO (6 B) + TPDO (6 B) per drive + SYNC (1 B). Used for the bus-load report.
std::uint32_t cycle_bits_on_wire(std::size_t nodes) noexcept;
// Worst-case bits of one classic 11-bit data frame with `payload` bytes (stuffing, IFS included).
std::uint32_t frame_bits(int payload) noexcept;

}  // namespace arkin::hal
