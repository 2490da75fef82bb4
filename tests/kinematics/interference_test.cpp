// Link proxies and the per-frame interference check on the seed arm (models/seed_arm.toml): collision
// masks at known poses against known obstacles, the tool sphere, bad input, capacity, and no heap.
#include "kinematics/interference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "base/heap_guard.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/ik_numerical.hpp"
#include "kinematics/link_proxies.hpp"
#include "kinematics/reach_envelope.hpp"
#include "tests/kinematics/test_models.hpp"

namespace arkin::kinematics {
namespace {

using Eigen::Vector3d;
using testing::shipped;

ObstacleGeometry box(const Vector3d& centre, const Vector3d& size) {
  return {ObstacleKind::kBox, Pose3::translation(centre), size};
}
ObstacleGeometry cylinder(const Vector3d& centre, double radius, double height) {
  return {ObstacleKind::kCylinder, Pose3::translation(centre), {radius, radius, height}};
}

InterferenceModel build(const RobotModel& m, const std::vector<ObstacleGeometry>& obstacles,
                        const LinkProxyOptions& options = {}) {
  BuiltInterference built = make_interference_model(m, obstacles, options);
  EXPECT_TRUE(built.model.has_value()) << built.error;
  return built.model ? *built.model : InterferenceModel{};
}

InterferenceResult check_at(const RobotModel& m, const InterferenceModel& interference, const JointVector& q) {
  KinData data;
  EXPECT_TRUE(forward_kinematics(m, data, q).is_ok());
  InterferenceResult result;
  EXPECT_TRUE(check_interference(interference, data, result).is_ok());
  return result;
}

// Seed arm at q = 0 (straight up): capsules turret z 0.05..0.15 r 0.06, upper arm 0.15..0.40 r 0.05,
// forearm 0.40..0.62 r 0.028, end effector 0.62..0.68 (tool) r 0.015, all on the z axis.
TEST(LinkProxies, SeedArmCapsulesFollowTheModel) {
  const RobotModel m = shipped("seed_arm");
  const LinkProxies links = make_link_proxies(m);
  ASSERT_EQ(links.count, 4);  // no tool sphere: the model's [tool] gives no collision_radius
  KinData data;
  ASSERT_TRUE(forward_kinematics(m, data, m.zero()).is_ok());
  const double z[5] = {0.05, 0.15, 0.40, 0.62, 0.68};
  const double radius[4] = {0.06, 0.05, 0.028, 0.015};
  for (int i = 0; i < 4; ++i) {
    const LinkProxy& p = links.proxies[static_cast<std::size_t>(i)];
    EXPECT_EQ(p.body, i);
    EXPECT_NEAR((p.a.in_world(data) - Vector3d(0, 0, z[i])).norm(), 0.0, 1e-12) << i;
    EXPECT_NEAR((p.b.in_world(data) - Vector3d(0, 0, z[i + 1])).norm(), 0.0, 1e-12) << i;
    EXPECT_DOUBLE_EQ(p.radius, radius[i]);
  }
  EXPECT_EQ(links.proxies[3].b.segment, -1);  // the end effector runs to the tool frame
}

TEST(LinkProxies, RadiusFittedToVisualBoundsWithoutCollisionRadius) {
  RobotModel m = shipped("seed_arm");
  for (Body& b : m.bodies) b.collision_radius = -1.0;
  std::vector<BodyBounds> bounds(m.bodies.size());
  bounds[1] = {Vector3d(-0.03, -0.04, -0.01), Vector3d(0.03, 0.04, 0.26), false};  // upper arm, body frame
  LinkProxyOptions options;
  options.default_radius_m = 0.01;
  options.tool_radius_m = 0.02;
  options.body_bounds = bounds;
  const LinkProxies links = make_link_proxies(m, options);
  ASSERT_EQ(links.count, 5);
  // Farthest corner (0.03, 0.04, z) from the body-z segment 0..0.25 is at the side: hypot(0.03, 0.04) beyond
  // the ends it is hypot(0.05, 0.01).
  EXPECT_NEAR(links.proxies[1].radius, std::hypot(0.05, 0.01), 1e-12);
  EXPECT_DOUBLE_EQ(links.proxies[0].radius, 0.01);
  EXPECT_EQ(links.proxies[4].body, -1);
  EXPECT_DOUBLE_EQ(links.proxies[4].radius, 0.02);
}

TEST(Interference, StraightUpArmTouchesOnlyTheBoxBesideTheUpperArm) {
  const RobotModel m = shipped("seed_arm");
  // x 0.04..0.44, y -0.25..0.25, z 0.375..0.625: 0.04 m from the arm's axis, beside upper arm, forearm, flange.
  const InterferenceModel interference = build(m, {box({0.24, 0.0, 0.5}, {0.4, 0.5, 0.25})});
  const InterferenceResult r = check_at(m, interference, m.zero());
  EXPECT_EQ(r.colliding_bodies, 1u << 1);  // upper arm r 0.05 > 0.04; forearm 0.028 and flange 0.015 are clear
  EXPECT_EQ(r.colliding_links, 1);
  EXPECT_EQ(r.colliding_obstacles, 1u);
  EXPECT_EQ(r.obstacle_count, 1);
  EXPECT_NEAR(r.clearance_m[0], 0.04 - 0.05, 1e-12);
  EXPECT_EQ(r.closest_body[0], 1);
  EXPECT_NEAR(r.min_clearance_m, -0.01, 1e-12);
  EXPECT_FALSE(r.tool_colliding);
}

TEST(Interference, HorizontalArmOverAPostAndOnATable) {
  const RobotModel m = shipped("seed_arm");
  JointVector q = m.zero();
  q[1] = std::numbers::pi / 2;  // shoulder: the arm points along +x at z = 0.15
  // A post under the forearm (x 0.32..0.40, top z 0.125: 0.025 below the forearm axis, r 0.028) and a
  // table plate whose top z = 0 is 0.05 below the turret's capsule start (r 0.06).
  const InterferenceModel touching =
      build(m, {cylinder({0.36, 0.0, 0.0}, 0.04, 0.25), box({0.0, 0.0, -0.05}, {1.0, 1.0, 0.1})});
  const InterferenceResult r = check_at(m, touching, q);
  EXPECT_EQ(r.colliding_bodies, (1u << 2) | (1u << 0));
  EXPECT_EQ(r.bodies_touching[0], 1u << 2);
  EXPECT_EQ(r.bodies_touching[1], 1u << 0);
  EXPECT_EQ(r.colliding_links, 2);
  EXPECT_EQ(r.colliding_obstacles, 0b11u);
  EXPECT_NEAR(r.clearance_m[0], 0.025 - 0.028, 1e-6);
  EXPECT_EQ(r.closest_body[0], 2);
  EXPECT_NEAR(r.clearance_m[1], 0.05 - 0.06, 1e-12);

  // A shorter post (top z 0.1) clears the forearm by 0.022 m; the arm straight up clears it by more.
  const InterferenceModel clear = build(m, {cylinder({0.36, 0.0, 0.0}, 0.04, 0.2)});
  const InterferenceResult free_pass = check_at(m, clear, q);
  EXPECT_EQ(free_pass.colliding_bodies, 0u);
  EXPECT_EQ(free_pass.colliding_links, 0);
  EXPECT_NEAR(free_pass.clearance_m[0], 0.05 - 0.028, 1e-6);
  EXPECT_GT(check_at(m, clear, m.zero()).clearance_m[0], 0.2);
}

TEST(Interference, RotatedObstacleUsesItsOwnFrame) {
  const RobotModel m = shipped("seed_arm");
  // A cylinder lying along world x (its z axis turned onto x), centred 0.1 m beside the straight-up
  // forearm: radius 0.08 reaches to 0.02 of the axis, inside the forearm's 0.028.
  ObstacleGeometry lying = cylinder({0.0, 0.1, 0.5}, 0.08, 0.3);
  lying.T_world_obstacle = Pose3::from_axis_angle(Vector3d::UnitY(), std::numbers::pi / 2, {0.0, 0.1, 0.5});
  const InterferenceResult r = check_at(m, build(m, {lying}), m.zero());
  EXPECT_EQ(r.colliding_bodies, 1u << 2);
  EXPECT_NEAR(r.clearance_m[0], 0.02 - 0.028, 1e-6);
}

TEST(Interference, ToolSphereCountsAsALink) {
  const RobotModel m = shipped("seed_arm");
  LinkProxyOptions options;
  options.tool_radius_m = 0.02;
  // x 0.018..0.218, z 0.66..0.80: 0.018 from the tool origin (sphere r 0.02), clear of the flange (r 0.015).
  const InterferenceModel interference = build(m, {box({0.118, 0.0, 0.73}, {0.2, 0.2, 0.14})}, options);
  const InterferenceResult r = check_at(m, interference, m.zero());
  EXPECT_TRUE(r.tool_colliding);
  EXPECT_EQ(r.colliding_bodies, 0u);
  EXPECT_EQ(r.colliding_links, 1);
  EXPECT_EQ(r.closest_body[0], -1);
  EXPECT_NEAR(r.clearance_m[0], 0.018 - 0.02, 1e-12);
}

TEST(Interference, NoObstaclesMeansInfiniteClearance) {
  const RobotModel m = shipped("seed_arm");
  const InterferenceResult r = check_at(m, build(m, {}), m.zero());
  EXPECT_EQ(r.colliding_links, 0);
  EXPECT_EQ(r.pairs_tested, 0);
  EXPECT_TRUE(std::isinf(r.min_clearance_m));
}

TEST(Interference, NonFiniteLinkPoseIsAStatusNotACrash) {
  const RobotModel m = shipped("seed_arm");
  const InterferenceModel interference = build(m, {box({0.0, 0.0, 0.3}, {0.1, 0.1, 0.1})});
  KinData data;
  ASSERT_TRUE(forward_kinematics(m, data, m.zero()).is_ok());
  data.T_world_child[static_cast<std::size_t>(m.bodies[2].segment)].t.x() = std::nan("");
  InterferenceResult r;
  r.colliding_links = 7;
  const Status s = check_interference(interference, data, r);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(r.colliding_links, 0);
  EXPECT_EQ(r.colliding_bodies, 0u);
  data.T_world_tool.t.z() = INFINITY;  // the tool point too
  data.T_world_child[static_cast<std::size_t>(m.bodies[2].segment)].t.x() = 0.0;
  EXPECT_EQ(check_interference(interference, data, r).code(), StatusCode::kInvalidArgument);
}

TEST(Interference, StartUpRejectsBadObstaclesAndTooMany) {
  const RobotModel m = shipped("seed_arm");
  EXPECT_EQ(make_interference_model(m, std::vector{box({0, 0, 0}, {0.1, 0.0, 0.1})}).error,
            "obstacle[0]: size must be positive and finite");
  ObstacleGeometry nan_pose = box({0, 0, std::nan("")}, {0.1, 0.1, 0.1});
  EXPECT_FALSE(make_interference_model(m, std::vector{box({0, 0, 1}, {1, 1, 1}), nan_pose}).model.has_value());
  EXPECT_EQ(make_interference_model(m, std::vector{box({0, 0, 1}, {1, 1, 1}), nan_pose}).error,
            "obstacle[1]: pose must be finite with a proper rotation");
  ObstacleGeometry sheared = box({0, 0, 1}, {1, 1, 1});
  sheared.T_world_obstacle.R(0, 1) = 0.5;
  EXPECT_FALSE(make_interference_model(m, std::vector{sheared}).model.has_value());
  const std::vector<ObstacleGeometry> many(kMaxObstacles + 1, box({0, 0, 1}, {0.1, 0.1, 0.1}));
  const BuiltInterference over = make_interference_model(m, many);
  EXPECT_FALSE(over.model.has_value());
  EXPECT_NE(over.error.find("capacity kMaxObstacles = 16"), std::string::npos) << over.error;
  EXPECT_TRUE(make_interference_model(m, std::span(many).first(kMaxObstacles)).model.has_value());
}

// Every pair the bounding-sphere test skips could not have changed the answer: compare against checking
// each link alone (one capsule, one obstacle, no pruning) over many configurations.
TEST(Interference, PruningKeepsTheExactMinimumAndMasks) {
  const RobotModel m = shipped("seed_arm");
  const std::vector<ObstacleGeometry> obstacles = {box({0.3, 0.1, 0.2}, {0.2, 0.1, 0.4}),
                                                   cylinder({-0.2, -0.2, 0.3}, 0.05, 0.6),
                                                   box({0.0, 0.0, -0.05}, {1.0, 1.0, 0.1})};
  const InterferenceModel interference = build(m, obstacles);
  KinData data;
  int collisions = 0, pruned = 0;
  for (int k = 1; k <= 300; ++k) {
    ASSERT_TRUE(forward_kinematics(m, data, restart_point(m, k)).is_ok());
    InterferenceResult r;
    ASSERT_TRUE(check_interference(interference, data, r).is_ok());
    std::uint32_t mask = 0;
    for (int i = 0; i < 3; ++i) {
      double best = INFINITY;
      for (int l = 0; l < interference.links.count; ++l) {
        const LinkProxy& p = interference.links.proxies[static_cast<std::size_t>(l)];
        const double c = capsule_clearance(interference.obstacles[static_cast<std::size_t>(i)], p.a.in_world(data),
                                           p.b.in_world(data), p.radius);
        best = std::min(best, c);
        if (c <= 0.0 && p.body >= 0) mask |= 1u << p.body;
      }
      // Same function, maybe inlined with other floating-point contraction (aarch64 FMA): not bit-equal.
      EXPECT_NEAR(r.clearance_m[static_cast<std::size_t>(i)], best, 1e-12) << k << " " << i;
    }
    EXPECT_EQ(r.colliding_bodies, mask) << k;
    EXPECT_LE(r.pairs_tested, interference.links.count * 3);
    collisions += r.colliding_links > 1;
    pruned += r.pairs_tested < interference.links.count * 3;
  }
  EXPECT_GT(collisions, 10);  // the samples do hit obstacles
  EXPECT_GT(pruned, 100);     // and pruning does skip work
}

TEST(Interference, PerFrameCheckDoesNotAllocate) {
  ASSERT_TRUE(heap_guard::active());
  const RobotModel m = shipped("seed_arm");
  LinkProxyOptions options;
  options.tool_radius_m = 0.03;
  std::vector<ObstacleGeometry> obstacles;
  for (std::size_t i = 0; i < kMaxObstacles; ++i) {  // the full capacity
    const double angle = 0.4 * static_cast<double>(i);
    obstacles.push_back(i % 2 ? box({0.4 * std::cos(angle), 0.4 * std::sin(angle), 0.2}, {0.1, 0.2, 0.3})
                              : cylinder({0.3 * std::cos(angle), 0.3 * std::sin(angle), 0.4}, 0.05, 0.2));
  }
  const InterferenceModel interference = build(m, obstacles, options);
  KinData data;
  InterferenceResult r;
  int contacts = 0;
  {
    heap_guard::Scope guard;
    for (int k = 1; k <= 200; ++k) {
      (void)forward_kinematics(m, data, restart_point(m, k));
      if (check_interference(interference, data, r).is_ok()) contacts += r.colliding_links;
    }
    EXPECT_EQ(guard.allocations(), 0u);
  }
  EXPECT_GT(contacts, 0);
}

// The envelope of the tool over the joint-limit box stays inside the model's geometric reach:
// shoulder at z 0.15, upper arm 0.25 + forearm 0.22 + tool 0.06 = 0.53 m from the shoulder.
TEST(ReachEnvelope, SeedArmInsideItsGeometricReachAndDeterministic) {
  const RobotModel m = shipped("seed_arm");
  const ReachEnvelope e = sample_reach_envelope(m, 600, 0.05);
  ASSERT_EQ(e.points.size(), 600u);
  double from_shoulder = 0.0;
  for (const Vector3d& p : e.points) from_shoulder = std::max(from_shoulder, (p - Vector3d(0, 0, 0.15)).norm());
  EXPECT_LE(from_shoulder, 0.53 + 1e-12);
  EXPECT_GT(from_shoulder, 0.45);
  EXPECT_LE(e.radial_max_m, 0.53 + 1e-12);
  EXPECT_GT(e.radial_max_m, 0.40);
  EXPECT_LE(e.max.z(), 0.68 + 1e-12);
  EXPECT_GE(e.min.z(), 0.15 - 0.53 - 1e-12);
  EXPECT_LT(e.radial_min_m, e.radial_max_m);
  EXPECT_GT(e.occupied_voxels, 20);
  EXPECT_DOUBLE_EQ(e.volume_m3, static_cast<double>(e.occupied_voxels) * 0.05 * 0.05 * 0.05);
  EXPECT_LT(e.volume_m3, 4.0 / 3.0 * std::numbers::pi * std::pow(0.53 + 0.1, 3));
  const ReachEnvelope again = sample_reach_envelope(m, 600, 0.05);
  EXPECT_EQ(again.points.back(), e.points.back());
  EXPECT_EQ(again.occupied_voxels, e.occupied_voxels);
  EXPECT_TRUE(sample_reach_envelope(m, 0, 0.05).points.empty());
  EXPECT_TRUE(sample_reach_envelope(m, 10, 0.0).points.empty());
}

}  // namespace
}  // namespace arkin::kinematics
