// Two doubles side by side in one 128-bit vector (GCC vector extensions: SSE2 on x86-64, NEON on aarch64; GCC splits
// it into scalars where there is no such unit). The kinematics computes twin quantities in its lanes: two angles,
// two branches' values, a velocity and an acceleration. Lane arithmetic is the scalar arithmetic, lane by lane.
#pragma once

#include <bit>
#include <cstdint>

#include "base/lanes.hpp"

namespace arkin::kinematics {

using Lanes = double __attribute__((vector_size(16)));
using LaneMask = lanes::MaskOf<Lanes>;  // a comparison's result: all ones or all zeros (64-bit integer lanes)
using lanes::choose;
using lanes::magnitudes;

inline constexpr std::int64_t kLaneSignBit = INT64_MIN;

// a with its sign flipped in the lanes where bit 63 of `signs` is set.
inline Lanes flip_signs(Lanes a, LaneMask signs) noexcept {
  return std::bit_cast<Lanes>(std::bit_cast<LaneMask>(a) ^ (signs & kLaneSignBit));
}

}  // namespace arkin::kinematics
