// The simulated arm's description: one CiA 402 drive per joint, in drive units (counts, counts/s).
// A drive knows nothing of radians; the master's scaling (bus_config.hpp) maps joints onto counts.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "hal/limits.hpp"

namespace arkin::hal {

// How a drive departs from the ideal one, to test a master's tolerance of real drives (docs/CAN.md,
// "arkin-arm personalities"). The default is the ideal drive: instant transitions, everything present.
struct DrivePersonality {
  enum class FixedMapping : std::uint8_t {
    kNone,     // 0x1600/0x1A00 and the PDO COB-IDs writable, PDOs disabled at power-on
    kMasters,  // read-only, preset to the master's mapping, PDOs valid from power-on
    kOther,    // read-only, TPDO1 = statusword + velocity actual (not what the master wants)
  };
  std::int64_t transition_ns = 0;          // each commanded CiA 402 transition (0 = instant)
  std::int64_t commutation_ns = 0;         // the first enable after power-on / reset node instead
  std::int64_t mode_display_delay_ns = 0;  // 0x6061 follows 0x6060 this much later
  FixedMapping fixed_mapping = FixedMapping::kNone;
  bool send_bootup = true;                // the boot-up message after power-on / reset
  bool minimal_od = false;                // no 0x60C2, 0x1016, 0x1018:02..04, 0x1008..0x100A, 0x6502
  std::uint32_t drop_every_nth_tpdo = 0;  // 0 = none lost
};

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
  DrivePersonality personality;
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

// Personalities for --profile: "slow-transitions,no-bootup" applies to every node of `model`;
// "4-6=fixed-mapping,no-bootup" to nodes 4..6 only (node list as --nodes). Combinable and cumulative over
// calls. Empty on success, else what is wrong (an unknown name is listed with the known ones).
std::string apply_profiles(const std::string& spec, ArmModel& model);
// The known names, comma-separated (for --help and errors).
const char* known_profiles() noexcept;
// The names that make up `p` ("default" for the ideal drive), comma-separated.
std::string personality_names(const DrivePersonality& p);

}  // namespace arkin::hal
