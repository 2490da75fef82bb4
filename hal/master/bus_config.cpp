#include "hal/master/bus_config.hpp"

#include <cmath>

#include "hal/canopen/cob_id.hpp"

namespace arkin::hal {

CanBusConfig default_bus_config(int first_node, std::size_t count, std::int64_t period_ns) {
  CanBusConfig c;
  c.nodes = count > limits::kMaxNodes ? limits::kMaxNodes : count;
  c.gate.joints = c.nodes;
  c.gate.period_ns = period_ns;
  for (std::size_t j = 0; j < c.nodes; ++j) {
    c.drives[j].node_id = first_node + static_cast<int>(j);
    c.drives[j].scaling.counts_per_rad = 100000.0;
    c.drives[j].scaling.sign = j == 1 ? -1 : 1;
    c.drives[j].scaling.offset_counts = j == 2 ? 5000 : 0;
    c.gate.limits[j] = JointLimits{-2.9, 2.9, 1.5, 8.0};
  }
  return c;
}

std::uint32_t lost_tpdo_limit(const CanBusConfig& c) noexcept {
  if (c.lost_tpdo_limit > 0) return c.lost_tpdo_limit;
  const std::int64_t in_100ms = c.gate.period_ns > 0 ? 100'000'000 / c.gate.period_ns : 0;
  return static_cast<std::uint32_t>(in_100ms < 5 ? 5 : in_100ms);
}

std::string validate(const CanBusConfig& c) {
  if (c.nodes == 0 || c.nodes > limits::kMaxNodes) return "nodes: expected 1.." + std::to_string(limits::kMaxNodes);
  if (c.gate.joints != c.nodes) return "gate.joints: must equal nodes";
  if (c.gate.period_ns < 100'000 || c.gate.period_ns > 1'000'000'000) return "period: expected 0.1 ms .. 1 s";
  for (std::size_t j = 0; j < c.nodes; ++j) {
    const std::string at = "drives[" + std::to_string(j) + "].";
    const DriveConfig& d = c.drives[j];
    if (d.node_id < 1 || d.node_id > 127) return at + "node_id: expected 1..127";
    if (d.node_id == c.master_node_id) return at + "node_id: equals the master's node id";
    for (std::size_t k = 0; k < j; ++k) {
      if (c.drives[k].node_id == d.node_id) return at + "node_id: used twice";
    }
    if (!(d.scaling.counts_per_rad > 0.0) || !std::isfinite(d.scaling.counts_per_rad)) {
      return at + "counts_per_rad: expected a positive number";
    }
    if (d.scaling.sign != 1 && d.scaling.sign != -1) return at + "sign: expected +1 or -1";
    const JointLimits& l = c.gate.limits[j];
    if (!(l.q_min < l.q_max)) return at + "limits: expected q_min < q_max";
    if (!(l.v_max > 0.0) || !(l.a_max > 0.0)) return at + "limits: expected v_max > 0 and a_max > 0";
  }
  if (c.sync_overflow < 2 || c.sync_overflow > 240) return "sync_overflow: expected 2..240";
  if (c.heartbeat_timeout_ns <= static_cast<std::int64_t>(c.drive_heartbeat_ms) * 1'000'000) {
    return "heartbeat_timeout: must exceed the drive heartbeat period";
  }
  if (c.transition_timeout_ns < 1'000'000 || c.transition_timeout_ns > 60'000'000'000) {
    return "transition_timeout: expected 1 ms .. 60 s";
  }
  if (c.boot_timeout_ns < 1'000'000 || c.boot_timeout_ns > 60'000'000'000) return "boot_timeout: expected 1 ms .. 60 s";
  if (c.boot_grace_ns < 0 || c.boot_grace_ns > 60'000'000'000) return "boot_grace: expected 0 .. 60 s";
  if (c.sdo_timeout_ns < 1'000'000 || c.sdo_timeout_ns > 10'000'000'000) return "sdo_timeout: expected 1 ms .. 10 s";
  if (c.sdo_retries < 0 || c.sdo_retries > 5) return "sdo_retries: expected 0..5";
  if (c.poll_interval_ns < 100'000 || c.poll_interval_ns > c.transition_timeout_ns) {
    return "poll_interval: expected 0.1 ms .. transition_timeout";
  }
  if (c.lost_tpdo_limit > 1000) return "lost_tpdo_limit: expected 1..1000 (0: the SYNCs in 100 ms)";
  return {};
}

StaticVector<CanFilter, limits::kMaxFilters> master_filters(const CanBusConfig& c) {
  StaticVector<CanFilter, limits::kMaxFilters> f;
  for (std::size_t j = 0; j < c.nodes; ++j) {
    const int n = c.drives[j].node_id;
    (void)f.push_back({canopen::emcy_id(n), 0x7FF});
    (void)f.push_back({canopen::tpdo1_id(n), 0x7FF});
    (void)f.push_back({canopen::sdo_tx_id(n), 0x7FF});
    (void)f.push_back({canopen::heartbeat_id(n), 0x7FF});
  }
  return f;
}

}  // namespace arkin::hal
