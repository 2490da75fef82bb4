// Joint angle (rad) <-> drive position (counts): counts = sign * q * counts_per_rad + offset_counts.
#pragma once

#include <cmath>
#include <cstdint>

namespace arkin::hal::cia402 {

struct JointScaling {
  double counts_per_rad = 100000.0;  // encoder counts per radian at the joint
  int sign = 1;                      // +1 or -1: drive direction vs. joint direction
  std::int32_t offset_counts = 0;    // counts at q = 0
};

// q must be finite and inside the joint limits (the gate guarantees both); the result saturates at int32.
inline std::int32_t to_counts(const JointScaling& s, double q_rad) noexcept {
  const double c = std::nearbyint(static_cast<double>(s.sign) * q_rad * s.counts_per_rad) + s.offset_counts;
  if (!(c > -2147483648.0)) return INT32_MIN;
  if (!(c < 2147483647.0)) return INT32_MAX;
  return static_cast<std::int32_t>(c);
}
inline double to_radians(const JointScaling& s, std::int32_t counts) noexcept {
  return static_cast<double>(s.sign) * (static_cast<double>(counts) - s.offset_counts) / s.counts_per_rad;
}

}  // namespace arkin::hal::cia402
