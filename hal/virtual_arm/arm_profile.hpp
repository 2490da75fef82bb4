// An arm profile for `arkin-arm --model FILE.toml`: the drives' envelope written in joint units (rad,
// rad/s, rad/s^2), in the robot model's own `limits = { lower, upper, velocity, acceleration }` shape so a
// model's joint limits can be copied over, and turned into drive units (counts) with the master's scaling.
// Start-up only (toml++ through arkin::config; allocates). Format (docs/CAN.md, "arkin-arm profiles"):
//
//   [defaults]                       # optional; any [[joint]] key except name and limits
//   lag_s = 0.004
//   [[joint]]                        # exactly one per drive node, in --nodes order
//   name = "base"                    # optional, for messages
//   limits = { lower = -2.967, upper = 2.967, velocity = 2.0, acceleration = 8.0 }
//   counts_per_rad = 100000.0        # scaling: counts = sign * q * counts_per_rad + offset_counts;
//   sign = 1                         #   absent = the master's default_bus_config for that joint
//   offset_counts = 0
//   initial = 0.0                    # rad at power-on (absent: the default model's)
//   lag_s, noise_counts, following_window (rad), following_timeout_ms: the motor model
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "hal/virtual_arm/arm_model.hpp"

namespace arkin::hal {

// Fills `out` for `count` drives on nodes first_node..; empty on success, else every problem, one per
// line, as "file:line: key: problem".
std::string load_arm_profile(const std::string& path, int first_node, std::size_t count, ArmModel& out);
std::string parse_arm_profile(std::string_view text, const std::string& name, int first_node, std::size_t count,
                              ArmModel& out);

}  // namespace arkin::hal
