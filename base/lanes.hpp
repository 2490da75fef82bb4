// Selects and sign work on GCC vector-extension lanes (SSE2 on x86-64, NEON on aarch64; GCC splits them into scalars
// where there is no such unit), for any lane type: the kinematics' two doubles, the rasterizer's four floats.
#pragma once

#include <bit>
#include <limits>
#include <type_traits>

namespace arkin::lanes {

// What comparing two such vectors gives: the same number of signed integer lanes, all ones or all zeros.
template <typename Vector>
using MaskOf = decltype(Vector{} < Vector{});

// mask ? a : b, lane by lane.
template <typename Vector>
inline Vector choose(MaskOf<Vector> mask, Vector a, Vector b) noexcept {
  using Mask = MaskOf<Vector>;
  return std::bit_cast<Vector>((std::bit_cast<Mask>(a) & mask) | (std::bit_cast<Mask>(b) & ~mask));
}

// |a|, lane by lane: the sign bits cleared.
template <typename Vector>
inline Vector magnitudes(Vector a) noexcept {
  using Mask = MaskOf<Vector>;
  using Lane = std::remove_cvref_t<decltype(Mask{}[0])>;
  return std::bit_cast<Vector>(std::bit_cast<Mask>(a) & std::numeric_limits<Lane>::max());
}

}  // namespace arkin::lanes
