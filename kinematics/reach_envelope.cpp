#include "kinematics/reach_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/ik_numerical.hpp"

namespace arkin::kinematics {

ReachEnvelope sample_reach_envelope(const RobotModel& model, int samples, double voxel_m,
                                    const std::function<void(double)>& on_progress) {
  ReachEnvelope envelope;
  if (samples < 1 || !(voxel_m > 0.0)) return envelope;
  envelope.voxel_m = voxel_m;
  envelope.points.reserve(static_cast<std::size_t>(samples));
  KinData data;
  const int step = std::max(1, samples / 100);
  for (int k = 1; k <= samples; ++k) {
    envelope.points.push_back(tool_pose(model, data, restart_point(model, k)).t);
    if (on_progress && k % step == 0) on_progress(static_cast<double>(k) / samples);
  }
  const Eigen::Vector3d& first = envelope.points.front();
  envelope.min = envelope.max = first;
  envelope.radial_min_m = envelope.radial_max_m = first.head<2>().norm();
  envelope.distance_min_m = envelope.distance_max_m = first.norm();
  std::vector<std::int64_t> voxels;
  voxels.reserve(envelope.points.size());
  for (const Eigen::Vector3d& p : envelope.points) {
    envelope.min = envelope.min.cwiseMin(p);
    envelope.max = envelope.max.cwiseMax(p);
    const double radial = p.head<2>().norm(), distance = p.norm();
    envelope.radial_min_m = std::min(envelope.radial_min_m, radial);
    envelope.radial_max_m = std::max(envelope.radial_max_m, radial);
    envelope.distance_min_m = std::min(envelope.distance_min_m, distance);
    envelope.distance_max_m = std::max(envelope.distance_max_m, distance);
  }
  // Voxel keys relative to the cloud's minimum corner: 21 bits per axis covers 2 million voxels a side.
  for (const Eigen::Vector3d& p : envelope.points) {
    const Eigen::Vector3d cell = ((p - envelope.min) / voxel_m).array().floor();
    const auto ix = static_cast<std::int64_t>(std::min(cell.x(), 2097151.0));
    const auto iy = static_cast<std::int64_t>(std::min(cell.y(), 2097151.0));
    const auto iz = static_cast<std::int64_t>(std::min(cell.z(), 2097151.0));
    voxels.push_back((ix << 42) | (iy << 21) | iz);
  }
  std::sort(voxels.begin(), voxels.end());
  envelope.occupied_voxels = std::unique(voxels.begin(), voxels.end()) - voxels.begin();
  envelope.volume_m3 = static_cast<double>(envelope.occupied_voxels) * voxel_m * voxel_m * voxel_m;
  return envelope;
}

}  // namespace arkin::kinematics
