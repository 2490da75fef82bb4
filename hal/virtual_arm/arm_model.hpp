// The simulated arm's description: one CiA 402 drive per joint, in drive units (counts, counts/s).
// A drive knows nothing of radians; the master's scaling (bus_config.hpp) maps joints onto counts.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "hal/limits.hpp"

namespace arkin::hal {

struct DriveModel {
  std::int32_t min_counts = -300000;  // software position limits 0x607D:01/02
  std::int32_t max_counts = 300000;
  double v_max = 200000.0;                  // counts/s the motor can do
  double a_max = 2.0e6;                     // counts/s^2 (also the quick-stop deceleration)
  double lag_s = 0.004;                     // first-order position-loop lag
  int noise_counts = 2;                     // uniform encoder noise, +/- counts
  std::uint32_t following_window = 20000;   // 0x6065, counts
  std::uint16_t following_timeout_ms = 20;  // 0x6066
  std::int32_t initial_counts = 0;          // where the joint stands at power-on
};

struct ArmModel {
  std::size_t nodes = 0;
  std::array<int, limits::kMaxNodes> node_ids{};
  std::array<DriveModel, limits::kMaxNodes> drives{};
  std::uint32_t vendor_id = 0x00000A4C;  // 0x1018:01
  std::uint32_t product_code = 0x00402001;
  std::uint32_t revision = 0x00010000;
};

// `count` drives on nodes first_node.., the default envelope (accepts default_bus_config's).
ArmModel default_arm_model(int first_node, std::size_t count);

// Named variants for --model: "default"; "sluggish" (a_max and v_max so low that the master's envelope
// causes following errors: the fault path). Empty error on success.
std::string arm_model_by_name(const std::string& name, int first_node, std::size_t count, ArmModel& out);

}  // namespace arkin::hal
