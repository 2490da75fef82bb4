#include "hal/virtual_arm/arm_model.hpp"

namespace arkin::hal {

ArmModel default_arm_model(int first_node, std::size_t count) {
  ArmModel m;
  m.nodes = count > limits::kMaxNodes ? limits::kMaxNodes : count;
  for (std::size_t j = 0; j < m.nodes; ++j) {
    m.node_ids[j] = first_node + static_cast<int>(j);
    m.drives[j] = DriveModel{};
    m.drives[j].initial_counts = static_cast<std::int32_t>(j) * 1000;  // joints do not all start at zero
  }
  return m;
}

std::string arm_model_by_name(const std::string& name, int first_node, std::size_t count, ArmModel& out) {
  out = default_arm_model(first_node, count);
  if (name == "default") return {};
  if (name == "sluggish") {
    for (std::size_t j = 0; j < out.nodes; ++j) {
      out.drives[j].v_max = 20000.0;
      out.drives[j].a_max = 2.0e5;
      out.drives[j].following_window = 5000;
    }
    return {};
  }
  return "--model: unknown arm model '" + name + "' (expected default, sluggish or a profile file ending in .toml)";
}

}  // namespace arkin::hal
