#include "hal/virtual_arm/bus_arm.hpp"

#include <algorithm>
#include <cmath>

#include "hal/cia402/joint_scaling.hpp"

namespace arkin::hal {

ArmModel arm_model_for(const CanBusConfig& bus) {
  ArmModel m = default_arm_model(bus.nodes > 0 ? bus.drives[0].node_id : 1, bus.nodes);
  for (std::size_t j = 0; j < m.nodes; ++j) {
    const cia402::JointScaling& s = bus.drives[j].scaling;
    const JointLimits& l = bus.gate.limits[j];
    m.node_ids[j] = bus.drives[j].node_id;
    DriveModel& d = m.drives[j];
    const std::int32_t a = cia402::to_counts(s, l.q_min), b = cia402::to_counts(s, l.q_max);
    d.min_counts = std::min(a, b);
    d.max_counts = std::max(a, b);
    // Some headroom over the gate's limits: the motor follows, it does not limit.
    d.v_max = 1.5 * l.v_max * s.counts_per_rad;
    d.a_max = 2.0 * l.a_max * s.counts_per_rad;
    d.following_window = static_cast<std::uint32_t>(std::min(2.0e9, 0.2 * s.counts_per_rad));
    // Joints start inside their range, near (but not at) zero, as the default model's do.
    const double q0 = std::clamp(0.01 * static_cast<double>(j), l.q_min, l.q_max);
    d.initial_counts = cia402::to_counts(s, q0);
    d.noise_counts = std::max(1, static_cast<int>(std::lround(2e-5 * s.counts_per_rad)));
  }
  return m;
}

}  // namespace arkin::hal
