#include "render/scene_extent.hpp"

#include <algorithm>
#include <cmath>

namespace arkin::render {

SceneExtent scene_extent(const MeshSet& meshes, std::span<const Pose3> T_cam_body) noexcept {
  SceneExtent e;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (const MeshInstance& inst : meshes.instances()) {
    if (inst.body >= T_cam_body.size()) {
      continue;
    }
    const Mesh& m = meshes.meshes()[inst.mesh];
    const Eigen::Matrix3d A = Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(inst.linear).cast<double>();
    const Eigen::Vector3d a(inst.translation[0], inst.translation[1], inst.translation[2]);
    const Pose3& T = T_cam_body[inst.body];
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner((c & 1) ? m.bounds_max[0] : m.bounds_min[0],
                                   (c & 2) ? m.bounds_max[1] : m.bounds_min[1],
                                   (c & 4) ? m.bounds_max[2] : m.bounds_min[2]);
      const Eigen::Vector3d p = T.R * (inst.identity ? corner : Eigen::Vector3d(A * corner + a)) + T.t;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  if (lo.x() <= hi.x()) {
    e.size_m = (hi - lo).maxCoeff();
    e.nearest_z = lo.z();
    e.farthest_z = hi.z();
  }
  return e;
}

void merge_extent(SceneExtent& e, const SceneExtent& more) noexcept {
  if (more.empty()) {
    return;
  }
  if (e.empty()) {
    e = more;
    return;
  }
  e.nearest_z = std::min(e.nearest_z, more.nearest_z);
  e.farthest_z = std::max(e.farthest_z, more.farthest_z);
  e.size_m = std::max({e.size_m, more.size_m, e.farthest_z - e.nearest_z});
}

RenderCamera with_planes(const RenderCamera& camera, NearFar p) noexcept {
  RenderCamera c = camera;
  if (p.near_m > 0 && p.far_m > p.near_m && std::isfinite(p.far_m)) {
    c.near_m = static_cast<float>(p.near_m);
    c.far_m = static_cast<float>(p.far_m);
  }
  return c;
}

NearFar near_far_for(const SceneExtent& e, NearFar fallback) noexcept {
  if (e.empty() || !(e.farthest_z > 0)) {
    return fallback;
  }
  NearFar p;
  p.near_m = std::clamp(0.1 * e.size_m, 0.001, 0.02);
  p.far_m = std::max(1.25 * e.farthest_z + 0.1 * e.size_m, 10 * p.near_m);
  return p;
}

}  // namespace arkin::render
