#include "kinematics/interference.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "kinematics/shape_distance.hpp"

namespace arkin::kinematics {

BuiltInterference make_interference_model(const RobotModel& model, std::span<const ObstacleGeometry> obstacles,
                                          const LinkProxyOptions& options) {
  BuiltInterference built;
  if (obstacles.size() > kMaxObstacles) {
    built.error = std::to_string(obstacles.size()) +
                  " obstacles, capacity kMaxObstacles = " + std::to_string(kMaxObstacles) +
                  " (kinematics/interference_limits.hpp)";
    return built;
  }
  InterferenceModel m;
  m.links = make_link_proxies(model, options);
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const ObstacleGeometry& o = obstacles[i];
    const std::string where = "obstacle[" + std::to_string(i) + "]: ";
    if (!o.T_world_obstacle.is_finite() ||
        !(std::abs(o.T_world_obstacle.R.determinant() - 1.0) < 1e-6 &&
          (o.T_world_obstacle.R.transpose() * o.T_world_obstacle.R - Eigen::Matrix3d::Identity()).norm() < 1e-6)) {
      built.error = where + "pose must be finite with a proper rotation";
      return built;
    }
    if (!o.size.allFinite() || !(o.size.minCoeff() > 0.0)) {
      built.error = where + "size must be positive and finite";
      return built;
    }
    InterferenceModel::Prepared& p = m.obstacles[i];
    p.kind = o.kind;
    p.T_obstacle_world = o.T_world_obstacle.inverse();
    p.centre_world = o.T_world_obstacle.t;
    if (o.kind == ObstacleKind::kBox) {
      p.half_extents = 0.5 * o.size;
      p.bounding_radius = p.half_extents.norm();
    } else {
      p.half_extents = Eigen::Vector3d(o.size.x(), o.size.x(), 0.5 * o.size.z());
      p.bounding_radius = std::hypot(o.size.x(), 0.5 * o.size.z());
    }
  }
  m.obstacle_count = static_cast<int>(obstacles.size());
  built.model = m;
  return built;
}

double capsule_clearance(const InterferenceModel::Prepared& obstacle, const Eigen::Vector3d& a_world,
                         const Eigen::Vector3d& b_world, double radius) noexcept {
  const Eigen::Vector3d a = obstacle.T_obstacle_world * a_world;
  const Eigen::Vector3d b = obstacle.T_obstacle_world * b_world;
  const double distance = obstacle.kind == ObstacleKind::kBox
                              ? segment_box_distance(a, b, obstacle.half_extents)
                              : segment_cylinder_distance(a, b, obstacle.half_extents.x(), obstacle.half_extents.z());
  return distance - radius;
}

Status check_interference(const InterferenceModel& interference, const KinData& data,
                          InterferenceResult& result) noexcept {
  result = InterferenceResult{};
  constexpr double kInf = std::numeric_limits<double>::infinity();
  result.min_clearance_m = kInf;
  const LinkProxies& links = interference.links;
  for (int l = 0; l < links.count; ++l) {
    const LinkProxy& link = links.proxies[static_cast<std::size_t>(l)];
    if (!link.a.in_world(data).allFinite() || !link.b.in_world(data).allFinite()) {
      result.min_clearance_m = kInf;
      return {StatusCode::kInvalidArgument, "interference: a link pose is not finite"};
    }
  }
  result.obstacle_count = interference.obstacle_count;
  for (int i = 0; i < interference.obstacle_count; ++i) {
    const auto& obstacle = interference.obstacles[static_cast<std::size_t>(i)];
    const Eigen::Vector3d& centre = obstacle.centre_world;
    double best = kInf;
    int best_body = kNoLink;
    for (int l = 0; l < links.count; ++l) {
      const LinkProxy& link = links.proxies[static_cast<std::size_t>(l)];
      const Eigen::Vector3d& a = link.a.in_world(data);
      const Eigen::Vector3d& b = link.b.in_world(data);
      // The obstacle lies inside its bounding sphere: the capsule is at least this far from it.
      const double lower_bound = point_segment_distance(centre, a, b) - obstacle.bounding_radius - link.radius;
      if (lower_bound > 0.0 && lower_bound >= best) continue;
      ++result.pairs_tested;
      const double clearance = capsule_clearance(obstacle, a, b, link.radius);
      if (clearance < best) {
        best = clearance;
        best_body = link.body;
      }
      if (clearance <= 0.0) {
        result.colliding_obstacles |= 1u << i;
        if (link.body >= 0) {
          result.bodies_touching[static_cast<std::size_t>(i)] |= 1u << link.body;
          result.colliding_bodies |= 1u << link.body;
        } else {
          result.tool_colliding = true;
        }
      }
    }
    result.clearance_m[static_cast<std::size_t>(i)] = best;
    result.closest_body[static_cast<std::size_t>(i)] = best_body;
    result.min_clearance_m = std::min(result.min_clearance_m, best);
  }
  result.colliding_links = std::popcount(result.colliding_bodies) + (result.tool_colliding ? 1 : 0);
  return Status::ok();
}

}  // namespace arkin::kinematics
