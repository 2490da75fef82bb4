// The extent of a posed mesh set as the camera sees it, and near/far planes that fit it. Start-up or per frame
// (no heap, bounded by the instance count).
#pragma once

#include <span>

#include "base/pose.hpp"
#include "render/mesh_set.hpp"

namespace arkin::render {

struct SceneExtent {
  double size_m = 0;         // largest side of the axis-aligned box (camera frame) around every instance's bounds
  double nearest_z = 1e300;  // camera z of the nearest / farthest corner
  double farthest_z = -1e300;
  [[nodiscard]] bool empty() const noexcept { return !(farthest_z >= nearest_z); }
};

// The corners of every instance's mesh bounds, at its body pose T_cam_body[instance.body] (instances of bodies
// beyond the span are left out).
SceneExtent scene_extent(const MeshSet& meshes, std::span<const Pose3> T_cam_body) noexcept;

struct NearFar {
  double near_m = 0.02;
  double far_m = 50.0;
};

// Planes for a scene of that extent: far = 1.25 x the farthest corner's depth + 0.1 x the extent, near =
// 0.1 x the extent clamped to 1 mm..2 cm; `fallback` when nothing lies in front of the camera.
NearFar near_far_for(const SceneExtent& e, NearFar fallback = {}) noexcept;

}  // namespace arkin::render
