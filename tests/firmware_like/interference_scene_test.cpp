// A scene's [[obstacles]] through to the interference check on the seed arm: the pose is relative to the
// robot base, box sizes are full extents, a cylinder is radius + height about its z axis.
#include <gtest/gtest.h>

#include <numbers>

#include "firmware_like/loop/obstacle_geometry.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/model_toml.hpp"

namespace {

using namespace arkin;

const char* kScene = R"(
[[markers]]
family = "tag36h11"
id = 0
size_m = 0.08
role = "base"

[[markers]]
family = "aruco_4x4_50"
id = 7
size_m = 0.05
role = "sensor"

[robot]
model = "models/seed_arm.toml"

# 0.045 m beside the straight-up upper arm (capsule r 0.05), x 0.045..0.245, z 0.2..0.3.
[[obstacles]]
name = "crate"
shape = "box"
pose = { translation = [0.145, 0.0, 0.25] }
size = [0.2, 0.2, 0.1]

# Lying along x (its z axis turned onto world x), 0.1 m beside the forearm: reaches 0.02 of its axis.
[[obstacles]]
name = "pipe"
shape = "cylinder"
pose = { translation = [0.0, 0.1, 0.5], rpy_deg = [0.0, 90.0, 0.0] }
radius = 0.08
height = 0.3

# Far away.
[[obstacles]]
shape = "cylinder"
pose = { translation = [1.0, 1.0, 0.0] }
radius = 0.05
height = 0.2
)";

TEST(InterferenceScene, SceneObstaclesCollideWithTheSeedArm) {
  const scene::LoadResult loaded = scene::load_scene_from_string(kScene, "interference.toml", ".");
  ASSERT_TRUE(loaded.scene) << loaded.errors;
  const kinematics::BuiltModel built = kinematics::load_model(loaded.scene->robot_model);
  ASSERT_TRUE(built.model) << built.error_text();
  const kinematics::RobotModel& model = *built.model;
  const std::vector<kinematics::ObstacleGeometry> obstacles = scene::obstacle_geometry(loaded.scene->obstacles);
  ASSERT_EQ(obstacles.size(), 3u);
  const kinematics::BuiltInterference interference = kinematics::make_interference_model(model, obstacles);
  ASSERT_TRUE(interference.model) << interference.error;

  kinematics::KinData data;
  ASSERT_TRUE(kinematics::forward_kinematics(model, data, model.zero()).is_ok());
  kinematics::InterferenceResult r;
  ASSERT_TRUE(kinematics::check_interference(*interference.model, data, r).is_ok());
  EXPECT_EQ(r.colliding_bodies, (1u << 1) | (1u << 2));  // upper arm on the crate, forearm on the pipe
  EXPECT_EQ(r.colliding_links, 2);
  EXPECT_EQ(r.colliding_obstacles, 0b011u);
  EXPECT_NEAR(r.clearance_m[0], 0.045 - 0.05, 1e-12);
  EXPECT_NEAR(r.clearance_m[1], 0.02 - 0.028, 1e-6);
  EXPECT_GT(r.clearance_m[2], 1.0);

  // Turned away by the base joint (half a turn) and bent back at the shoulder, the arm clears the crate.
  kinematics::JointVector q = model.zero();
  q[0] = std::numbers::pi - 0.2;
  q[1] = 0.6;
  ASSERT_TRUE(kinematics::forward_kinematics(model, data, q).is_ok());
  ASSERT_TRUE(kinematics::check_interference(*interference.model, data, r).is_ok());
  EXPECT_EQ(r.bodies_touching[0], 0u);
  EXPECT_GT(r.clearance_m[0], 0.0);
}

}  // namespace
