// Interference of the robot's links with real obstacles (boxes, cylinders), checked every frame after
// forward kinematics: which bodies touch an obstacle, how many links, and each obstacle's clearance.
//
// Frames: obstacle poses are T_world_obstacle in the model's world frame, which is the robot base of a
// scene (the base communication frame on marker 0): a scene's T_base_obstacle is used as is.
// Shapes (the scene's convention): a box of full extents size = (x, y, z) centred at its frame origin;
// a cylinder of radius size.x() about its frame's z axis, height size.z(), centred at its origin.
// Links are capsules (kinematics/link_proxies.hpp). Units m.
//
// Clearance of a link to an obstacle = distance from the capsule's axis segment to the solid minus the
// capsule radius: positive is free space, <= 0 is contact (touching counts as contact). Once the axis
// enters the solid the clearance is -radius (a lower bound, not a penetration depth). Box distances are
// exact; cylinder distances within the bound in kinematics/shape_distance.hpp.
//
// Start-up: make_interference_model() (validates, may allocate). Per frame: check_interference(), no
// allocation, fixed work (at most kMaxLinkProxies x kMaxObstacles pair tests, fewer when a bounding-sphere
// test proves a pair can neither touch nor be its obstacle's closest link).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "base/pose.hpp"
#include "base/status.hpp"
#include "kinematics/interference_limits.hpp"
#include "kinematics/kin_data.hpp"
#include "kinematics/link_proxies.hpp"
#include "kinematics/robot_model.hpp"

namespace arkin::kinematics {

enum class ObstacleKind : std::uint8_t { kBox, kCylinder };

// An obstacle as kinematics sees it (the scene's [[obstacles]] entries convert one to one).
struct ObstacleGeometry {
  ObstacleKind kind = ObstacleKind::kBox;
  Pose3 T_world_obstacle;
  Eigen::Vector3d size{0, 0, 0};  // box: full extents x, y, z; cylinder: radius, radius, height (along z)
};

struct InterferenceModel {
  LinkProxies links;
  struct Prepared {
    ObstacleKind kind = ObstacleKind::kBox;
    Pose3 T_obstacle_world;                                  // inverse pose: link points into the shape frame
    Eigen::Vector3d centre_world = Eigen::Vector3d::Zero();  // obstacle frame origin in the world
    Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  // box: x, y, z; cylinder: radius, -, half height
    double bounding_radius = 0.0;                            // sphere about the origin holding the solid
  };
  std::array<Prepared, kMaxObstacles> obstacles{};
  int obstacle_count = 0;
};

struct BuiltInterference {
  std::optional<InterferenceModel> model;
  std::string error;  // "obstacle[i]: problem" when model is empty
};

// Checks the obstacles (count <= kMaxObstacles, finite poses with a rotation, positive finite sizes) and
// builds the link proxies from the model (LinkProxyOptions as in kinematics/link_proxies.hpp).
BuiltInterference make_interference_model(const RobotModel& model, std::span<const ObstacleGeometry> obstacles,
                                          const LinkProxyOptions& options = {});

inline constexpr int kNoLink = -2;

struct InterferenceResult {
  std::uint32_t colliding_bodies = 0;     // bit b: body b touches some obstacle
  bool tool_colliding = false;            // the tool sphere touches some obstacle
  int colliding_links = 0;                // proxies (bodies + tool sphere) in contact
  std::uint32_t colliding_obstacles = 0;  // bit i: obstacle i is touched by some link
  int obstacle_count = 0;
  std::array<double, kMaxObstacles> clearance_m{};             // per obstacle: minimum over the links
  std::array<int, kMaxObstacles> closest_body{};               // the link achieving it: body, -1 tool, kNoLink none
  std::array<std::uint32_t, kMaxObstacles> bodies_touching{};  // per obstacle, bit b: body b in contact
  double min_clearance_m = 0.0;                                // over all obstacles; +inf without obstacles
  int pairs_tested = 0;                                        // exact distance evaluations (work counter)
};

// data: after forward_kinematics() for the model `interference` was built from. kInvalidArgument (and a
// cleared result) when a link end point is not finite.
Status check_interference(const InterferenceModel& interference, const KinData& data,
                          InterferenceResult& result) noexcept;

// Clearance (m) of one capsule (segment [a, b] in the world, radius) to one prepared obstacle.
double capsule_clearance(const InterferenceModel::Prepared& obstacle, const Eigen::Vector3d& a_world,
                         const Eigen::Vector3d& b_world, double radius) noexcept;

}  // namespace arkin::kinematics
