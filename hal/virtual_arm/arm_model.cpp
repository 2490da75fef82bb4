#include "hal/virtual_arm/arm_model.hpp"

#include <algorithm>
#include <vector>

#include "hal/virtual_arm/node_list.hpp"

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
  return "--model: unknown arm model '" + name +
         "' (expected default, sluggish or an arm profile file ending in .toml)";
}

namespace {

// Times as REAL_WORLD.md describes real drives: tens of ms per transition, 100 ms for commutation.
constexpr std::int64_t kSlowTransitionNs = 20'000'000;
constexpr std::int64_t kCommutationSearchNs = 100'000'000;
constexpr std::int64_t kLateModeDisplayNs = 20'000'000;
constexpr std::uint32_t kLossyTpdoEvery = 50;

bool apply_one(const std::string& name, DrivePersonality& p) {
  if (name == "slow-transitions") {
    p.transition_ns = kSlowTransitionNs;
    p.commutation_ns = kCommutationSearchNs;
  } else if (name == "late-mode-display") {
    p.mode_display_delay_ns = kLateModeDisplayNs;
  } else if (name == "fixed-mapping") {
    p.fixed_mapping = DrivePersonality::FixedMapping::kMasters;
  } else if (name == "fixed-mapping-other") {
    p.fixed_mapping = DrivePersonality::FixedMapping::kOther;
  } else if (name == "no-bootup") {
    p.send_bootup = false;
  } else if (name == "minimal-od") {
    p.minimal_od = true;
  } else if (name == "lossy-tpdo") {
    p.drop_every_nth_tpdo = kLossyTpdoEvery;
  } else {
    return false;
  }
  return true;
}

}  // namespace

const char* known_profiles() noexcept {
  return "slow-transitions, late-mode-display, fixed-mapping, fixed-mapping-other, no-bootup, minimal-od, lossy-tpdo";
}

std::string personality_names(const DrivePersonality& p) {
  std::string names;
  auto add = [&](bool on, const char* name) {
    if (on) names += (names.empty() ? "" : ",") + std::string(name);
  };
  add(p.transition_ns > 0 || p.commutation_ns > 0, "slow-transitions");
  add(p.mode_display_delay_ns > 0, "late-mode-display");
  add(p.fixed_mapping == DrivePersonality::FixedMapping::kMasters, "fixed-mapping");
  add(p.fixed_mapping == DrivePersonality::FixedMapping::kOther, "fixed-mapping-other");
  add(!p.send_bootup, "no-bootup");
  add(p.minimal_od, "minimal-od");
  add(p.drop_every_nth_tpdo > 0, "lossy-tpdo");
  return names.empty() ? "default" : names;
}

std::string apply_profiles(const std::string& spec, ArmModel& model) {
  std::string names = spec;
  std::vector<int> ids;
  if (const std::size_t eq = spec.find('='); eq != std::string::npos) {
    if (std::string e = parse_node_list(spec.substr(0, eq), limits::kMaxNodes, ids); !e.empty()) {
      return "--profile " + spec + ": " + e;
    }
    for (int id : ids) {
      if (std::find(model.node_ids.begin(), model.node_ids.begin() + static_cast<long>(model.nodes), id) ==
          model.node_ids.begin() + static_cast<long>(model.nodes)) {
        return "--profile " + spec + ": node " + std::to_string(id) + " is not one of the arm's nodes";
      }
    }
    names = spec.substr(eq + 1);
  } else {
    ids.assign(model.node_ids.begin(), model.node_ids.begin() + static_cast<long>(model.nodes));
  }
  if (names.empty()) return "--profile " + spec + ": no personality named";
  DrivePersonality probe;
  std::vector<std::string> list;
  for (std::size_t at = 0; at <= names.size();) {
    const std::size_t comma = std::min(names.find(',', at), names.size());
    list.push_back(names.substr(at, comma - at));
    at = comma + 1;
  }
  for (const std::string& name : list) {
    if (!apply_one(name, probe)) {
      return "--profile: unknown personality '" + name + "' (known: " + known_profiles() + ")";
    }
  }
  for (std::size_t j = 0; j < model.nodes; ++j) {
    if (std::find(ids.begin(), ids.end(), model.node_ids[j]) == ids.end()) continue;
    for (const std::string& name : list) (void)apply_one(name, model.drives[j].personality);
  }
  return {};
}

}  // namespace arkin::hal
