// The drives of a real arm, as its integrator writes them down: per joint the node id, the scaling from
// joint radians to drive counts (counts per motor revolution and gear ratio, or counts per radian), the
// direction, the home offset, optional limits and an optional EDS; and the bus timing. One format for a
// drives file (`arkin can-stream --drives FILE`, `[can] drives = "FILE"` in a scene) and for a scene's own
// `[can]` table (docs/CAN.md, "Drive configuration"). Start-up only (toml++ through arkin::config; allocates).
//
//   period_ms = 4                      # SYNC period; every timing key is optional (docs/CAN.md)
//   transition_timeout_ms = 1000       # per CiA 402 transition
//   [defaults]                         # any [[drive]] key but name and node
//   counts_per_rev = 131072            # encoder counts per motor revolution
//   [[drive]]                          # one per joint, in joint order
//   name = "shoulder_pan"
//   node = 1
//   gear_ratio = 101                   # motor revolutions per joint revolution (default 1)
//   sign = -1                          # counts = sign * q * counts_per_rad + home_offset_counts
//   home_offset_counts = 12000
//   limits = { lower = -3.0, upper = 3.0, velocity = 2.0, acceleration = 8.0 }  # each optional: narrows the model's
//   eds = "servo.eds"                  # relative to this file
#pragma once

#include <array>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hal/master/bus_config.hpp"

namespace arkin::config {
class Reader;
}

namespace arkin::hal {

// What the file says of one joint's limits; absent values come from the robot model (or kDefaultEnvelope).
struct GivenLimits {
  std::optional<double> lower, upper, velocity, acceleration;  // rad, rad/s, rad/s^2
};

// The command gate's envelope where neither the file nor a robot model says anything.
inline constexpr JointLimits kDefaultEnvelope{-2.9, 2.9, 1.5, 8.0};

struct DriveSetup {
  CanBusConfig bus;  // nodes, scaling, timing; gate.limits and objects are set by finish_drive_setup
  std::array<GivenLimits, limits::kMaxNodes> limits{};
  std::array<std::string, limits::kMaxNodes> names{};
  std::array<std::string, limits::kMaxNodes> eds{};  // resolved paths; empty: none
  std::string source;                                // "drives.toml", or "scene.toml [can]"
};

// Reads a drives table: a drives file's root, or a scene's [can] table, whose own keys the caller lists in
// `also_known` (so they are not reported as unknown). Problems go to the reader's errors ("file:line: key:
// problem"). `base_folder` resolves relative EDS paths.
void read_drive_setup(const config::Reader& table, const std::string& base_folder,
                      std::initializer_list<std::string_view> also_known, DriveSetup& out);

// The bus timing keys of a drives table (period_ms, heartbeat_timeout_ms, transition_timeout_ms, ...): only the
// keys present change `bus`. A scene's [can] table gives them for the demo arm's drives too.
void read_bus_timing(const config::Reader& table, CanBusConfig& bus);
// The timing fields (everything but the drives, the gate and the period) from one bus to another.
void copy_bus_timing(const CanBusConfig& from, CanBusConfig& to);

// A drives file. Empty on success, else every problem, one per line.
std::string load_drive_file(const std::string& path, DriveSetup& out);

// The final bus: each joint's gate limits are the file's within the robot model's (`model_limits`, one per
// joint, may be null: kDefaultEnvelope), checked against the 32-bit count range; each EDS read and turned
// into the drive's DriveObjects. Empty on success, else what is wrong, naming the drive and the file.
std::string finish_drive_setup(DriveSetup& setup, const std::vector<JointLimits>* model_limits);

// The demo arm's drives (default_bus_config) for `nodes`: what `arkin-arm`'s default model expects. Only
// for buses that are not a real arm's: loopback and vcan interfaces (see needs_drive_file).
DriveSetup demo_drive_setup(const std::vector<int>& nodes, std::int64_t period_ns);

// A real interface (anything but "loopback" and vcan*) must be given the arm's own drives: the demo
// scaling (a reversed joint 2, an offset on joint 3) would move a real arm wrongly.
bool needs_drive_file(const std::string& interface);

}  // namespace arkin::hal
