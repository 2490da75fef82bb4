// The scene's [[obstacles]] as the interference check's obstacles (kinematics/interference.hpp): the
// same shapes and size convention, and the scene's T_base_obstacle is the model's T_world_obstacle (the
// robot model's world frame is the robot base). Start-up only (allocates the vector).
#pragma once

#include <vector>

#include "firmware_like/scene/scene.hpp"
#include "kinematics/interference.hpp"

namespace arkin::scene {

inline std::vector<kinematics::ObstacleGeometry> obstacle_geometry(const std::vector<Obstacle>& obstacles) {
  std::vector<kinematics::ObstacleGeometry> out;
  out.reserve(obstacles.size());
  for (const Obstacle& o : obstacles) {
    out.push_back(
        {o.shape == ObstacleShape::kCylinder ? kinematics::ObstacleKind::kCylinder : kinematics::ObstacleKind::kBox,
         o.T_base_obstacle, o.size});
  }
  return out;
}

}  // namespace arkin::scene
