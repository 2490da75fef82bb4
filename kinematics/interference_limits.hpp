// Fixed capacities of the interference check (kinematics/interference.hpp). The result arrays and the
// model are sized by these; nothing grows at run time.
#pragma once

#include <cstddef>

#include "base/limits.hpp"

namespace arkin::kinematics {

// Real obstacles declared in a scene ([[obstacles]] in scenes/*.toml). More is a start-up error.
inline constexpr std::size_t kMaxObstacles = 16;
// Link proxies: one capsule per body plus the optional tool sphere. Body masks are 32-bit words.
inline constexpr std::size_t kMaxLinkProxies = limits::kMaxBodies + 1;
static_assert(limits::kMaxBodies <= 32, "colliding-body masks are std::uint32_t");

}  // namespace arkin::kinematics
