// The reachable envelope of the tool: the joint-limit box sampled deterministically (the Halton points of
// restart_point() in kinematics/ik_numerical.hpp, one prime base per DOF), the tool frame origin of each
// sample by forward kinematics, and summary figures of the cloud. Offline / start-up tool (`arkin
// workspace`): allocates. Positions in the model's world frame (the robot base), metres.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "kinematics/robot_model.hpp"

namespace arkin::kinematics {

struct ReachEnvelope {
  std::vector<Eigen::Vector3d> points;  // tool origins, one per sample, world frame
  double radial_min_m = 0.0;            // horizontal distance from the world z axis, sqrt(x^2 + y^2)
  double radial_max_m = 0.0;
  double distance_min_m = 0.0;  // distance from the world origin
  double distance_max_m = 0.0;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // bounding box of the cloud
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  double voxel_m = 0.0;
  long occupied_voxels = 0;  // distinct cubes of side voxel_m holding at least one sample
  double volume_m3 = 0.0;    // occupied_voxels * voxel_m^3: an estimate that grows with the sample count
};

// samples >= 1, voxel_m > 0 (callers check; invalid values give an empty envelope).
// `on_progress(fraction)`, when given, is called about every 1 % of the samples.
ReachEnvelope sample_reach_envelope(const RobotModel& model, int samples, double voxel_m,
                                    const std::function<void(double)>& on_progress = {});

}  // namespace arkin::kinematics
