#include "hal/virtual_arm/arm_profile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "base/config/reader.hpp"
#include "hal/master/bus_config.hpp"

namespace arkin::hal {
namespace {

constexpr double kMaxCounts = 2147483647.0;

// A key of the joint's table, else of [defaults], else the fallback.
struct JointKeys {
  const config::Reader& joint;
  const config::Reader* defaults;
  const config::Reader& where(std::string_view key) const {
    return joint.has(key) || defaults == nullptr || !defaults->has(key) ? joint : *defaults;
  }
  double positive(std::string_view key, double fallback) const { return where(key).positive_number_or(key, fallback); }
  double number(std::string_view key, double min, double max, double fallback) const {
    return where(key).number_in_or(key, min, max, fallback);
  }
  std::int64_t integer(std::string_view key, std::int64_t min, std::int64_t max, std::int64_t fallback) const {
    return where(key).integer_in_or(key, min, max, fallback);
  }
};

std::string read_profile(const config::Reader& root, int first_node, std::size_t count, ArmModel& out) {
  root.reject_unknown_keys({"defaults", "joint"});
  const std::optional<config::Reader> defaults = root.optional_table("defaults");
  if (defaults) {
    defaults->reject_unknown_keys({"counts_per_rad", "sign", "offset_counts", "initial", "lag_s", "noise_counts",
                                   "following_window", "following_timeout_ms"});
  }
  const std::vector<config::Reader> joints = root.tables("joint");
  if (joints.size() != count) {
    root.error("joint", "expected " + std::to_string(count) + " [[joint]] tables (one per node of --nodes), got " +
                            std::to_string(joints.size()));
    return root.errors().text();
  }
  out = default_arm_model(first_node, count);
  const CanBusConfig master = default_bus_config(first_node, count, 4'000'000);
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const config::Reader& joint = joints[j];
    joint.reject_unknown_keys({"name", "limits", "counts_per_rad", "sign", "offset_counts", "initial", "lag_s",
                               "noise_counts", "following_window", "following_timeout_ms"});
    const JointKeys keys{joint, defaults ? &*defaults : nullptr};
    (void)joint.string_or("name", "");
    const config::Reader limits = joint.table("limits");
    limits.reject_unknown_keys({"lower", "upper", "velocity", "acceleration", "effort"});
    const std::size_t problems_before = root.errors().messages().size();
    const double lower = limits.number("lower"), upper = limits.number("upper");
    const double velocity = limits.positive_number("velocity"), acceleration = limits.positive_number("acceleration");
    if (root.errors().messages().size() == problems_before && !(lower < upper)) {
      limits.error("upper", "expected upper > lower");
    }
    const double cpr = keys.positive("counts_per_rad", master.drives[j].scaling.counts_per_rad);
    const std::int64_t sign = keys.integer("sign", -1, 1, master.drives[j].scaling.sign);
    if (sign == 0) keys.where("sign").error("sign", "expected 1 or -1, got 0");
    const double offset = static_cast<double>(
        keys.integer("offset_counts", -1'000'000'000, 1'000'000'000, master.drives[j].scaling.offset_counts));
    DriveModel& d = out.drives[j];
    const double c_lower = static_cast<double>(sign) * lower * cpr + offset;
    const double c_upper = static_cast<double>(sign) * upper * cpr + offset;
    if (std::max(std::abs(c_lower), std::abs(c_upper)) > kMaxCounts) {
      limits.error("lower", "lower/upper times counts_per_rad exceed the drive's 32-bit position range");
    }
    if (!root.ok()) continue;
    d.min_counts = static_cast<std::int32_t>(std::floor(std::min(c_lower, c_upper)));
    d.max_counts = static_cast<std::int32_t>(std::ceil(std::max(c_lower, c_upper)));
    d.v_max = velocity * cpr;
    d.a_max = acceleration * cpr;
    d.lag_s = keys.number("lag_s", 0.0, 1.0, d.lag_s);
    d.noise_counts = static_cast<int>(keys.integer("noise_counts", 0, 100000, d.noise_counts));
    d.following_window =
        static_cast<std::uint32_t>(std::llround(keys.positive("following_window", d.following_window / cpr) * cpr));
    d.following_timeout_ms =
        static_cast<std::uint16_t>(keys.integer("following_timeout_ms", 1, 65535, d.following_timeout_ms));
    const double initial_rad =
        keys.number("initial", lower, upper, (static_cast<double>(d.initial_counts) - offset) / (sign * cpr));
    d.initial_counts = static_cast<std::int32_t>(std::llround(static_cast<double>(sign) * initial_rad * cpr + offset));
  }
  return root.ok() ? std::string() : root.errors().text();
}

}  // namespace

std::string parse_arm_profile(std::string_view text, const std::string& name, int first_node, std::size_t count,
                              ArmModel& out) {
  const config::Loaded loaded = config::load_string(text, name);
  if (!loaded.reader) return loaded.error;
  return read_profile(*loaded.reader, first_node, count, out);
}

std::string load_arm_profile(const std::string& path, int first_node, std::size_t count, ArmModel& out) {
  const config::Loaded loaded = config::load_file(path);
  if (!loaded.reader) return loaded.error;
  return read_profile(*loaded.reader, first_node, count, out);
}

}  // namespace arkin::hal
