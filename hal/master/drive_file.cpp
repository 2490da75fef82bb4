#include "hal/master/drive_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "base/config/reader.hpp"
#include "hal/canopen/eds.hpp"

namespace arkin::hal {
namespace {

constexpr double kMaxCounts = 2147483647.0;

// A key of the drive's table, else of [defaults].
struct DriveKeys {
  const config::Reader& drive;
  const config::Reader* defaults;
  [[nodiscard]] const config::Reader& where(std::string_view key) const {
    return drive.has(key) || defaults == nullptr || !defaults->has(key) ? drive : *defaults;
  }
};

std::int64_t ms_to_ns(double ms) {
  return static_cast<std::int64_t>(std::llround(ms * 1e6));
}

}  // namespace

void read_bus_timing(const config::Reader& t, CanBusConfig& bus) {
  const auto ms_key = [&](std::string_view key, double min, double max, std::int64_t& ns) {
    if (t.has(key)) ns = ms_to_ns(t.number_in(key, min, max));
  };
  const auto ms16 = [&](std::string_view key, std::int64_t min, std::int64_t max, std::uint16_t& value) {
    if (t.has(key)) value = static_cast<std::uint16_t>(t.integer_in(key, min, max));
  };
  ms_key("period_ms", 0.25, 100.0, bus.gate.period_ns);
  ms_key("heartbeat_timeout_ms", 60.0, 30000.0, bus.heartbeat_timeout_ns);
  ms_key("transition_timeout_ms", 1.0, 60000.0, bus.transition_timeout_ns);
  ms_key("boot_timeout_ms", 1.0, 60000.0, bus.boot_timeout_ns);
  ms_key("boot_grace_ms", 0.0, 60000.0, bus.boot_grace_ns);
  ms_key("sdo_timeout_ms", 1.0, 10000.0, bus.sdo_timeout_ns);
  ms16("drive_heartbeat_ms", 1, 10000, bus.drive_heartbeat_ms);
  ms16("master_heartbeat_ms", 10, 10000, bus.master_heartbeat_ms);
  ms16("drive_master_timeout_ms", 20, 60000, bus.drive_master_timeout_ms);
  if (t.has("lost_tpdo_limit"))
    bus.lost_tpdo_limit = static_cast<std::uint32_t>(t.integer_in("lost_tpdo_limit", 1, 1000));
  if (t.has("sdo_retries")) bus.sdo_retries = static_cast<int>(t.integer_in("sdo_retries", 0, 5));
  if (t.has("master_node_id")) bus.master_node_id = static_cast<int>(t.integer_in("master_node_id", 1, 127));
  if (t.has("heartbeat_timeout_ms") && !t.has("drive_master_timeout_ms")) {
    // The drives give the master twice as long as the master gives them (as can-stream always did).
    bus.drive_master_timeout_ms =
        static_cast<std::uint16_t>(std::min<std::int64_t>(60000, 2 * bus.heartbeat_timeout_ns / 1'000'000));
  }
}

void copy_bus_timing(const CanBusConfig& from, CanBusConfig& to) {
  to.heartbeat_timeout_ns = from.heartbeat_timeout_ns;
  to.transition_timeout_ns = from.transition_timeout_ns;
  to.boot_timeout_ns = from.boot_timeout_ns;
  to.boot_grace_ns = from.boot_grace_ns;
  to.sdo_timeout_ns = from.sdo_timeout_ns;
  to.sdo_retries = from.sdo_retries;
  to.drive_heartbeat_ms = from.drive_heartbeat_ms;
  to.master_heartbeat_ms = from.master_heartbeat_ms;
  to.drive_master_timeout_ms = from.drive_master_timeout_ms;
  to.lost_tpdo_limit = from.lost_tpdo_limit;
  to.master_node_id = from.master_node_id;
  to.poll_interval_ns = from.poll_interval_ns;
}

namespace {

void read_limits(const config::Reader& drive, GivenLimits& given) {
  if (!drive.has("limits")) return;
  const config::Reader l = drive.table("limits");
  l.reject_unknown_keys({"lower", "upper", "velocity", "acceleration", "effort"});
  if (l.has("lower")) given.lower = l.number_in("lower", -1e6, 1e6);
  if (l.has("upper")) given.upper = l.number_in("upper", -1e6, 1e6);
  if (l.has("velocity")) given.velocity = l.positive_number("velocity");
  if (l.has("acceleration")) given.acceleration = l.positive_number("acceleration");
  if (given.lower && given.upper && !(*given.lower < *given.upper)) l.error("upper", "expected upper > lower");
}

std::string resolve(const std::string& base_folder, const std::string& path) {
  if (path.empty() || path.front() == '/' || base_folder.empty() || base_folder == ".") return path;
  return base_folder + "/" + path;
}

// What a drive's EDS says it has. The objects the master cannot do without are an error when missing.
std::string objects_from_eds(const canopen::Eds& eds, DriveObjects& o) {
  static constexpr struct {
    std::uint16_t index;
    std::uint8_t sub;
    const char* name;
  } kRequired[] = {{0x1000, 0, "device type"},        {0x1018, 1, "vendor id"},
                   {0x1400, 1, "RPDO1 COB-ID"},       {0x1600, 0, "RPDO1 mapping"},
                   {0x1800, 1, "TPDO1 COB-ID"},       {0x1A00, 0, "TPDO1 mapping"},
                   {0x6040, 0, "controlword"},        {0x6041, 0, "statusword"},
                   {0x6060, 0, "modes of operation"}, {0x6061, 0, "modes of operation display"},
                   {0x6064, 0, "position actual"},    {0x607A, 0, "target position"}};
  std::string missing;
  for (const auto& r : kRequired) {
    if (eds.find(r.index, r.sub) == nullptr) {
      char at[16];
      std::snprintf(at, sizeof(at), "0x%04X:%02X", r.index, r.sub);
      missing += std::string(missing.empty() ? "" : ", ") + at + " (" + r.name + ")";
    }
  }
  if (!missing.empty()) return "its EDS " + eds.file + " lacks " + missing + ": not a CSP drive arkin can drive";
  const auto writable = [&](std::uint16_t index) {
    const canopen::EdsObject* count = eds.find(index, 0);
    const canopen::EdsObject* first = eds.find(index, 1);
    return count != nullptr && count->writable() && (first == nullptr || first->writable());
  };
  o = DriveObjects{};
  o.from_eds = true;
  o.producer_heartbeat = eds.find(0x1017, 0) != nullptr;
  o.consumer_heartbeat = eds.find(0x1016, 1) != nullptr;
  o.product_code = eds.find(0x1018, 2) != nullptr;
  o.interpolation_period = eds.find(0x60C2, 1) != nullptr && eds.find(0x60C2, 2) != nullptr;
  o.supported_modes = eds.find(0x6502, 0) != nullptr;
  o.rpdo_mapping_writable = writable(0x1600);
  o.tpdo_mapping_writable = writable(0x1A00);
  return {};
}

}  // namespace

void read_drive_setup(const config::Reader& table, const std::string& base_folder,
                      std::initializer_list<std::string_view> also_known, DriveSetup& out) {
  static constexpr std::string_view kOwn[] = {"defaults",
                                              "drive",
                                              "period_ms",
                                              "heartbeat_timeout_ms",
                                              "transition_timeout_ms",
                                              "boot_timeout_ms",
                                              "boot_grace_ms",
                                              "sdo_timeout_ms",
                                              "sdo_retries",
                                              "drive_heartbeat_ms",
                                              "master_heartbeat_ms",
                                              "lost_tpdo_limit",
                                              "master_node_id",
                                              "drive_master_timeout_ms"};
  std::string expected;
  for (const std::string_view k : also_known) expected += (expected.empty() ? "" : ", ") + std::string(k);
  for (const std::string_view k : kOwn) expected += (expected.empty() ? "" : ", ") + std::string(k);
  for (const std::string& key : table.keys()) {
    const bool own = std::find(std::begin(kOwn), std::end(kOwn), key) != std::end(kOwn);
    const bool other = std::find(also_known.begin(), also_known.end(), key) != also_known.end();
    if (!own && !other) table.error(key, "unknown key (expected one of " + expected + ")");
  }
  CanBusConfig& bus = out.bus;
  read_bus_timing(table, bus);
  const std::optional<config::Reader> defaults = table.optional_table("defaults");
  if (defaults) {
    defaults->reject_unknown_keys(
        {"counts_per_rad", "counts_per_rev", "gear_ratio", "sign", "home_offset_counts", "limits", "eds"});
  }
  const std::vector<config::Reader> drives = table.tables("drive");
  if (drives.empty()) {
    table.error("drive", "expected at least one [[drive]] table (one per joint)");
    return;
  }
  if (drives.size() > limits::kMaxNodes) {
    table.error("drive", "expected at most " + std::to_string(limits::kMaxNodes) + " [[drive]] tables, got " +
                             std::to_string(drives.size()));
    return;
  }
  bus.nodes = drives.size();
  bus.gate.joints = drives.size();
  for (std::size_t j = 0; j < drives.size(); ++j) {
    const config::Reader& d = drives[j];
    d.reject_unknown_keys({"name", "node", "counts_per_rad", "counts_per_rev", "gear_ratio", "sign",
                           "home_offset_counts", "limits", "eds"});
    const DriveKeys keys{d, defaults ? &*defaults : nullptr};
    out.names[j] = d.string_or("name", "");
    DriveConfig& drive = bus.drives[j];
    drive.node_id = static_cast<int>(d.integer_in("node", 1, 127));
    for (std::size_t k = 0; k < j; ++k) {
      if (bus.drives[k].node_id == drive.node_id) {
        d.error("node", "node " + std::to_string(drive.node_id) + " is already drive[" + std::to_string(k) + "]");
      }
    }
    // The scaling comes whole from the drive's table when it gives one, else from [defaults].
    const bool own_scaling = d.has("counts_per_rad") || d.has("counts_per_rev");
    const config::Reader& scaling = own_scaling || !defaults ? d : *defaults;
    const bool per_rad = scaling.has("counts_per_rad"), per_rev = scaling.has("counts_per_rev");
    if (per_rad && per_rev) {
      scaling.error("counts_per_rev", "give counts_per_rad or counts_per_rev, not both");
    } else if (per_rad) {
      drive.scaling.counts_per_rad = scaling.positive_number("counts_per_rad");
      if (d.has("gear_ratio")) d.error("gear_ratio", "applies to counts_per_rev (counts_per_rad is at the joint)");
    } else if (per_rev) {
      const double counts = scaling.positive_number("counts_per_rev");
      const double gear = keys.where("gear_ratio").positive_number_or("gear_ratio", 1.0);
      drive.scaling.counts_per_rad = counts * gear / (2.0 * std::numbers::pi);
    } else {
      d.error("counts_per_rev", "expected counts_per_rev (and gear_ratio) or counts_per_rad, here or in [defaults]");
    }
    const std::int64_t sign = keys.where("sign").integer_in_or("sign", -1, 1, 1);
    if (sign == 0) keys.where("sign").error("sign", "expected 1 or -1, got 0");
    drive.scaling.sign = sign < 0 ? -1 : 1;
    drive.scaling.offset_counts = static_cast<std::int32_t>(
        keys.where("home_offset_counts").integer_in_or("home_offset_counts", -1'000'000'000, 1'000'000'000, 0));
    read_limits(keys.where("limits"), out.limits[j]);
    const std::string eds = keys.where("eds").string_or("eds", "");
    out.eds[j] = resolve(base_folder, eds);
  }
}

std::string load_drive_file(const std::string& path, DriveSetup& out) {
  const config::Loaded loaded = config::load_file(path);
  if (!loaded.reader) return loaded.error;
  const std::size_t slash = path.find_last_of('/');
  out.source = path;
  read_drive_setup(*loaded.reader, slash == std::string::npos ? "." : path.substr(0, slash), {}, out);
  return loaded.reader->ok() ? std::string() : loaded.reader->errors().text();
}

std::string finish_drive_setup(DriveSetup& setup, const std::vector<JointLimits>* model_limits) {
  CanBusConfig& bus = setup.bus;
  if (model_limits != nullptr && model_limits->size() != bus.nodes) {
    return setup.source + ": " + std::to_string(bus.nodes) + " drives for a robot model of " +
           std::to_string(model_limits->size()) + " joints (one drive per joint)";
  }
  for (std::size_t j = 0; j < bus.nodes; ++j) {
    const GivenLimits& g = setup.limits[j];
    JointLimits l = model_limits != nullptr ? (*model_limits)[j] : kDefaultEnvelope;
    // The stricter of the two: a drive's range inside the model's, and the reverse.
    if (g.lower) l.q_min = std::max(l.q_min, *g.lower);
    if (g.upper) l.q_max = std::min(l.q_max, *g.upper);
    if (g.velocity) l.v_max = std::min(l.v_max, *g.velocity);
    if (g.acceleration) l.a_max = std::min(l.a_max, *g.acceleration);
    const std::string at = setup.source + ": drive[" + std::to_string(j) + "] (node " +
                           std::to_string(bus.drives[j].node_id) + (setup.names[j].empty() ? "" : ", ") +
                           setup.names[j] + "): ";
    if (!(l.q_min < l.q_max)) return at + "its limits and the robot model's leave no range";
    const cia402::JointScaling& s = bus.drives[j].scaling;
    for (const double q : {l.q_min, l.q_max}) {
      const double counts = static_cast<double>(s.sign) * q * s.counts_per_rad + s.offset_counts;
      if (!(std::fabs(counts) < kMaxCounts)) {
        return at + "the joint range at this scaling leaves the drive's 32-bit position range (" + std::to_string(q) +
               " rad = " + std::to_string(counts) + " counts)";
      }
    }
    bus.gate.limits[j] = l;
    bus.drives[j].objects = DriveObjects{};
    if (!setup.eds[j].empty()) {
      canopen::Eds eds;
      if (std::string e = canopen::load_eds(setup.eds[j], eds); !e.empty()) return at + "eds: " + e;
      if (std::string e = objects_from_eds(eds, bus.drives[j].objects); !e.empty()) return at + e;
    }
  }
  if (std::string e = validate(bus); !e.empty()) return setup.source + ": " + e;
  return {};
}

DriveSetup demo_drive_setup(const std::vector<int>& nodes, std::int64_t period_ns) {
  DriveSetup setup;
  const std::size_t n = std::min(nodes.size(), limits::kMaxNodes);
  setup.bus = default_bus_config(nodes.empty() ? 1 : nodes.front(), n, period_ns);
  for (std::size_t j = 0; j < n; ++j) {
    setup.bus.drives[j].node_id = nodes[j];
    // The demo envelope is the drives' (arkin-arm's default model accepts it): it narrows the model's.
    const JointLimits& l = setup.bus.gate.limits[j];
    setup.limits[j] = GivenLimits{l.q_min, l.q_max, l.v_max, l.a_max};
  }
  setup.source = "the demo arm's drives";
  return setup;
}

bool needs_drive_file(const std::string& interface) {
  return interface != "loopback" && interface.rfind("vcan", 0) != 0;
}

}  // namespace arkin::hal
