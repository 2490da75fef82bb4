// The extent of a posed mesh set as the camera sees it, and near/far planes that fit it. Start-up or per frame
// (no heap, bounded by the instance count).
#pragma once

#include <span>

#include "base/pose.hpp"
#include "render/mesh_set.hpp"
#include "render/render_camera.hpp"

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

// Folds `more` into `e`: the depth range of both exactly; the size the largest of the two sizes and the joint
// depth range (a lower bound of the joint box's side, enough for the near plane's choice).
void merge_extent(SceneExtent& e, const SceneExtent& more) noexcept;

struct NearFar {
  double near_m = 0.02;
  double far_m = 50.0;
};

// Planes for a scene of that extent: far = 1.25 x the farthest corner's depth + 0.1 x the extent, near =
// 0.1 x the extent clamped to 1 mm..2 cm; `fallback` when nothing lies in front of the camera.
NearFar near_far_for(const SceneExtent& e, NearFar fallback = {}) noexcept;

// `camera` with the planes `p` (the intrinsics and clip window do not depend on them).
RenderCamera with_planes(const RenderCamera& camera, NearFar p) noexcept;

}  // namespace arkin::render
