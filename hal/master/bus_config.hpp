// CanBusConfig: the immutable description of one CANopen bus as the master drives it — which node is which
// joint, its scaling, the joint limits of the command gate, the SYNC period and the watchdog times.
// Built at start-up (default_bus_config or a loader); never changes while streaming.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "base/static_vector.hpp"
#include "hal/can/can_frame.hpp"
#include "hal/cia402/joint_scaling.hpp"
#include "hal/limits.hpp"
#include "hal/safety/command_gate.hpp"

namespace arkin::hal {

// Which optional objects a drive has. Without an EDS every one is assumed present and probed: an SDO abort
// 0x06020000 / 0x06090011 (no object / no sub-index) marks it absent and bring-up goes on without it. With an
// EDS (drive_file.hpp) the absent ones are known beforehand and never asked for.
struct DriveObjects {
  bool from_eds = false;
  bool producer_heartbeat = true;     // 0x1017
  bool consumer_heartbeat = true;     // 0x1016:01
  bool product_code = true;           // 0x1018:02
  bool interpolation_period = true;   // 0x60C2:01/02
  bool supported_modes = true;        // 0x6502
  bool rpdo_mapping_writable = true;  // 0x1400/0x1600: false = fixed, only read and compared
  bool tpdo_mapping_writable = true;  // 0x1800/0x1A00
};

struct DriveConfig {
  int node_id = 1;  // 1..127
  cia402::JointScaling scaling;
  DriveObjects objects;
};

struct CanBusConfig {
  std::size_t nodes = 0;  // joints; drives[0..nodes) and gate.joints == nodes
  std::array<DriveConfig, limits::kMaxNodes> drives{};
  GateModel gate;                                   // joint limits, the SYNC period (gate.period_ns)
  int master_node_id = 0x7F;                        // the master's heartbeat goes out on 0x700 + this
  std::uint16_t master_heartbeat_ms = 100;          // master heartbeat period
  std::uint16_t drive_heartbeat_ms = 50;            // written to each drive's 0x1017
  std::int64_t heartbeat_timeout_ns = 250'000'000;  // a drive silent this long is lost -> quick stop
  std::uint16_t drive_master_timeout_ms = 500;      // written to each drive's 0x1016:01 (drive consumes master)
  std::uint8_t sync_overflow = 240;                 // SYNC counter runs 1..sync_overflow
  std::int64_t sdo_timeout_ns = 200'000'000;
  int sdo_retries = 1;                           // a timed-out SDO request is sent again this many times
  std::int64_t boot_timeout_ns = 3'000'000'000;  // NMT reset -> every node found (boot-up message or SDO)
  std::int64_t boot_grace_ns =
      300'000'000;  // wait this long (at most boot_timeout) for boot-ups, then probe by SDO (0x1000)
  std::int64_t transition_timeout_ns = 1'000'000'000;  // per CiA 402 transition, and 0x6060 -> 0x6061
  std::int64_t poll_interval_ns = 2'000'000;           // statusword / 0x6061 polls while waiting
  // A drive's TPDO missing at this many SYNCs in a row -> safe stop; 0: the SYNCs in 100 ms, at least 5
  // (25 at 4 ms, 100 at 1 ms), see lost_tpdo_limit().
  std::uint32_t lost_tpdo_limit = 0;
};

// The seed 6-joint arm (or `count` joints) on nodes first_node.. with the given SYNC period: 100000
// counts/rad, joint 2 mounted reversed (sign -1), joint 3 with a 5000-count encoder offset, |q| <= 2.9 rad,
// 1.5 rad/s, 8 rad/s^2. The virtual arm's default model (virtual_arm/arm_model.hpp) accepts this envelope.
CanBusConfig default_bus_config(int first_node, std::size_t count, std::int64_t period_ns);

// The lost-TPDO limit in force: CanBusConfig::lost_tpdo_limit, or its default for the SYNC period.
std::uint32_t lost_tpdo_limit(const CanBusConfig& config) noexcept;

// Empty when the configuration is usable; else what is wrong, naming the field.
std::string validate(const CanBusConfig& config);

// The identifiers the master receives (EMCY, TPDO1, SDO response, heartbeat of each node): exactly these
// go into CAN_RAW_FILTER.
StaticVector<CanFilter, limits::kMaxFilters> master_filters(const CanBusConfig& config);

}  // namespace arkin::hal
