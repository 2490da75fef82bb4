// Deterministic random joint configurations for tests and benchmarks (no GoogleTest dependency).
#pragma once

#include <cstdint>

#include "kinematics/robot_model.hpp"

namespace arkin::kinematics::testing {

// splitmix64: the same numbers on every platform and standard library.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  double uniform(double lo, double hi) {
    state_ += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return lo + (hi - lo) * (static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0));
  }
  JointVector within_limits(const RobotModel& m, double margin = 0.0) {
    JointVector q(m.dof);
    for (int i = 0; i < m.dof; ++i) {
      const DofLimits& l = m.dof_limits[static_cast<std::size_t>(i)];
      q[i] = uniform(l.lower + margin, l.upper - margin);
    }
    return q;
  }

 private:
  std::uint64_t state_;
};

}  // namespace arkin::kinematics::testing
