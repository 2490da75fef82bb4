#include "firmware_like/scene/scene.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace {

using arkin::scene::load_scene_from_string;

const char* kMinimal = R"(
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
model = "arm.toml"
)";

TEST(Scene, ShippedDemoSceneLoads) {
  const auto loaded = arkin::scene::load_scene("scenes/demo.toml");
  ASSERT_TRUE(loaded.scene) << loaded.errors;
  const auto& scene = *loaded.scene;
  EXPECT_EQ(scene.mode, arkin::scene::Mode::kInteractive);
  EXPECT_EQ(scene.camera.source, "synthetic");
  ASSERT_NE(scene.marker_with_role(arkin::scene::MarkerRole::kBase), nullptr);
  EXPECT_EQ(scene.marker_with_role(arkin::scene::MarkerRole::kSensor)->id, 1);
  EXPECT_EQ(scene.robot_model, "models/seed_arm.toml");
  EXPECT_EQ(scene.can.nodes.size(), 6u);
  EXPECT_EQ(scene.can.period_ns, 4'000'000);
  EXPECT_EQ(scene.budgets.frame_ns, 2'500'000);
  ASSERT_EQ(scene.obstacles.size(), 1u);
  EXPECT_EQ(scene.obstacles[0].shape, arkin::scene::ObstacleShape::kCylinder);
  EXPECT_DOUBLE_EQ(scene.obstacles[0].size.z(), 0.10);
  EXPECT_EQ(scene.outputs.sinks.at(0), "mp4:out/demo.mp4");
  const auto* target = scene.frame_named("ee_target");
  ASSERT_NE(target, nullptr);
  // rpy (180, 0, 0): z of the tool points into marker 1.
  EXPECT_NEAR(target->T_marker_frame.R(2, 2), -1.0, 1e-12);
  EXPECT_NEAR(target->T_marker_frame.t.z(), 0.02, 1e-12);
}

TEST(Scene, DefaultsAndRelativePaths) {
  const auto loaded = load_scene_from_string(kMinimal, "mini.toml", "scenes");
  ASSERT_TRUE(loaded.scene) << loaded.errors;
  EXPECT_EQ(loaded.scene->robot_model, "scenes/arm.toml");
  EXPECT_EQ(loaded.scene->camera.width, 640);
  EXPECT_DOUBLE_EQ(loaded.scene->tracking.max_hand_speed_mps, 2.0);
  EXPECT_EQ(loaded.scene->tracking.detect_decimate, 1);
  EXPECT_EQ(loaded.scene->can.interface, "loopback");
  const auto decimated = load_scene_from_string(std::string(kMinimal) + "[tracking]\ndetect_decimate = 2\n", "d.toml");
  ASSERT_TRUE(decimated.scene) << decimated.errors;
  EXPECT_EQ(decimated.scene->tracking.detect_decimate, 2);
}

TEST(Scene, QuaternionPoses) {
  std::string text = std::string(kMinimal) +
                     "[[frames]]\nname = \"base\"\nmarker = 0\npose = { translation = [0.1, 0, 0], quaternion = "
                     "[0.7071067811865476, 0, 0, 0.7071067811865476] }\n";
  const auto loaded = load_scene_from_string(text, "q.toml");
  ASSERT_TRUE(loaded.scene) << loaded.errors;
  const auto& pose = loaded.scene->frames.at(0).T_marker_frame;
  EXPECT_NEAR(pose.R(1, 0), 1.0, 1e-12);  // 90 degrees about z
  EXPECT_NEAR(pose.t.x(), 0.1, 1e-12);
}

void expect_error(const std::string& text, const std::string& expected) {
  const auto loaded = load_scene_from_string(text, "scene.toml");
  EXPECT_FALSE(loaded.scene);
  EXPECT_NE(loaded.errors.find(expected), std::string::npos) << "errors were:\n" << loaded.errors;
}

TEST(Scene, BadInputGivesClearErrors) {
  expect_error("[robot]\nmodel = \"a\"\n", "scene.toml: markers: expected at least one [[markers]] entry");
  expect_error(std::string(kMinimal) + "[camera]\nwidth = \"wide\"\n",
               "scene.toml:17: camera.width: expected an integer in [16, 1920], got \"wide\"");
  expect_error(std::string(kMinimal) + "[camera]\nwidth = 4000\n",
               "camera.width: expected an integer in [16, 1920], got 4000");
  expect_error(std::string(kMinimal) + "[can]\nnodes = [1, 200]\n", "can.nodes: expected node ids 1..127, got 200");
  expect_error(std::string(kMinimal) + "[can]\nperiod_ms = -1\n",
               "can.period_ms: expected a number in [0.25, 100], got -1");
  expect_error(std::string(kMinimal) + "[budgets]\ndetect_us = \"fast\"\n",
               "budgets.detect_us: expected a number in [1, 1e+06], got \"fast\"");
  expect_error(std::string(kMinimal) + "colour = 3\n", "colour: unknown key");
  expect_error(
      "[[markers]]\nfamily = \"tag36h11\"\nid = 0\nsize_m = 0.05\nrole = \"base\"\npattern_file = \"a.patt\"\n"
      "[robot]\nmodel = \"a\"\n",
      "markers[0].pattern_file: only markers of family \"pattern\" have a pattern file");
  expect_error(std::string(kMinimal) + "[tracking]\ndetect_decimate = 4\n",
               "tracking.detect_decimate: expected an integer in [1, 2], got 4");
  expect_error("mode = \"live\"\n", "mode: expected one of \"interactive\" or \"replay\", got \"live\"");
  expect_error("[[markers]]\nfamily = \"qr\"\nid = 0\nsize_m = 0.05\nrole = \"base\"\n[robot]\nmodel = \"a\"\n",
               "scene.toml:2: markers[0].family: expected one of \"tag36h11\"");
  expect_error("[[markers]]\nfamily = \"tag36h11\"\nid = 0\nsize_m = 0\n[robot]\nmodel = \"a\"\n",
               "markers[0].size_m: expected a number in [0.005, 2], got 0");
  expect_error(std::string(kMinimal) + "[[markers]]\nfamily = \"tag36h11\"\nid = 0\nsize_m = 0.05\n",
               "markers[2].id: marker id 0 is declared twice");
  expect_error(std::string(kMinimal) + "[[frames]]\nname = \"x\"\nmarker = 9\n",
               "frames[0].marker: no [[markers]] entry has id 9");
  expect_error(std::string(kMinimal) + "[[frames]]\nname = \"x\"\nmarker = 0\npose = { quaternion = [1, 1, 0, 0] }\n",
               "frames[0].pose.quaternion: expected a unit quaternion");
  expect_error(std::string(kMinimal) + "[[obstacles]]\nshape = \"box\"\nsize = [0.1, -0.1, 0.1]\n",
               "obstacles[0].size: expected three positive extents in metres");
  expect_error("mode = \"replay\"\n" + std::string(kMinimal), "replay mode needs [replay] trajectory");
  expect_error("[[markers]]\nfamily = \"tag36h11\"\nid = 0\nsize_m = 0.05\n[robot]\nmodel = \"a\"\n",
               "interactive mode needs one marker with role \"base\" and one with role \"sensor\"");
  expect_error("[robot\n", "scene.toml:1:");
  expect_error(std::string(kMinimal) + "[overlays]\nforces = true\n", "overlays.forces: unknown key");
  expect_error(std::string(kMinimal) + "[overlays]\ntorques = 1\n", "overlays.torques:");
  expect_error(std::string(kMinimal) + "[follower]\nfrequency_hz = 0\n",
               "follower.frequency_hz: expected a number in [0.1, 50], got 0");
  expect_error(std::string(kMinimal) + "[follower]\nkp = 3\n", "follower.kp: unknown key");
}

TEST(Scene, LiveViewKeys) {
  const auto off = load_scene_from_string(kMinimal, "mini.toml", "scenes");
  ASSERT_TRUE(off.scene) << off.errors;
  EXPECT_EQ(off.scene->outputs.http, "");  // off unless asked
  EXPECT_DOUBLE_EQ(off.scene->outputs.http_fps, 10.0);
  EXPECT_EQ(off.scene->outputs.http_max_clients, 8);
  const auto on = load_scene_from_string(std::string(kMinimal) +
                                             "[outputs]\nhttp = \"0.0.0.0:8081\"\nhttp_fps = 5\nhttp_quality = 60\n"
                                             "http_max_clients = 3\nhttp_token = \"t0k\"\n",
                                         "on.toml");
  ASSERT_TRUE(on.scene) << on.errors;
  EXPECT_EQ(on.scene->outputs.http, "0.0.0.0:8081");
  EXPECT_DOUBLE_EQ(on.scene->outputs.http_fps, 5.0);
  EXPECT_EQ(on.scene->outputs.http_quality, 60);
  EXPECT_EQ(on.scene->outputs.http_max_clients, 3);
  EXPECT_EQ(on.scene->outputs.http_token, "t0k");
  expect_error(std::string(kMinimal) + "[outputs]\nhttp_max_clients = 0\n",
               "outputs.http_max_clients: expected an integer in [1, 64], got 0");
  expect_error(std::string(kMinimal) + "[outputs]\nhttp_quality = 101\n",
               "outputs.http_quality: expected an integer in [1, 100], got 101");
  expect_error(std::string(kMinimal) + "[outputs]\nhttp_port = 8080\n", "outputs.http_port: unknown key");
}

TEST(Scene, OverlaysFromTheTableAndFromACommandLineList) {
  const auto loaded = load_scene_from_string(
      std::string(kMinimal) + "[overlays]\nacceleration = true\ntorques = false\nreactions = true\n", "o.toml");
  ASSERT_TRUE(loaded.scene) << loaded.errors;
  const arkin::scene::Overlays& o = loaded.scene->overlays;
  EXPECT_TRUE(o.velocity);  // unchanged default
  EXPECT_TRUE(o.acceleration);
  EXPECT_FALSE(o.torques);
  EXPECT_TRUE(o.reactions);
  EXPECT_TRUE(o.effort);
  EXPECT_FALSE(loaded.scene->follower.enabled);
  const auto follower = load_scene_from_string(std::string(kMinimal) + "[follower]\ndamping_ratio = 0.3\n", "f.toml");
  ASSERT_TRUE(follower.scene) << follower.errors;
  EXPECT_TRUE(follower.scene->follower.enabled);  // the table turns it on
  EXPECT_EQ(follower.scene->follower.damping_ratio, 0.3);
  EXPECT_EQ(follower.scene->follower.frequency_hz, 3.0);

  arkin::scene::Overlays list;
  EXPECT_FALSE(arkin::scene::parse_overlay_list("torques,reactions", list));
  EXPECT_TRUE(list.torques && list.reactions);
  EXPECT_FALSE(list.velocity || list.acceleration || list.links || list.effort || list.legend);
  EXPECT_FALSE(arkin::scene::parse_overlay_list("all", list));
  EXPECT_TRUE(list.velocity && list.acceleration && list.links && list.torques && list.reactions && list.effort &&
              list.legend);
  EXPECT_FALSE(arkin::scene::parse_overlay_list("none", list));
  EXPECT_FALSE(list.velocity || list.torques || list.legend);
  const std::optional<std::string> error = arkin::scene::parse_overlay_list("velocity,forces", list);
  ASSERT_TRUE(error);
  EXPECT_NE(error->find("unknown overlay \"forces\""), std::string::npos) << *error;
  EXPECT_TRUE(arkin::scene::parse_overlay_list("velocity,", list));  // an empty name is not one of them
}

TEST(Scene, MissingFile) {
  const auto loaded = arkin::scene::load_scene("/nonexistent/scene.toml");
  EXPECT_FALSE(loaded.scene);
  EXPECT_EQ(loaded.errors, "/nonexistent/scene.toml: cannot open file");
}

}  // namespace

namespace {

TEST(SceneCan, InlineDrivesGiveTheArmsScalingAndTiming) {
  const std::string text = std::string(kMinimal) + R"(
[can]
interface = "can0"
period_ms = 2
transition_timeout_ms = 300
[can.defaults]
counts_per_rev = 131072
gear_ratio = 50
[[can.drive]]
node = 3
sign = -1
[[can.drive]]
node = 4
counts_per_rad = 40000
home_offset_counts = 77
)";
  const auto loaded = load_scene_from_string(text, "arm_scene.toml");
  ASSERT_TRUE(loaded.scene) << loaded.errors;
  const auto& can = loaded.scene->can;
  ASSERT_TRUE(can.drives);
  EXPECT_EQ(can.period_ns, 2'000'000);
  EXPECT_EQ(can.drives->bus.nodes, 2u);
  EXPECT_EQ(can.drives->bus.drives[0].node_id, 3);
  EXPECT_EQ(can.drives->bus.drives[0].scaling.sign, -1);
  EXPECT_NEAR(can.drives->bus.drives[0].scaling.counts_per_rad, 131072.0 * 50.0 / (2 * std::numbers::pi), 1e-6);
  EXPECT_EQ(can.drives->bus.drives[1].scaling.offset_counts, 77);
  EXPECT_EQ(can.drives->bus.transition_timeout_ns, 300'000'000);
}

TEST(SceneCan, TimingKeysApplyToTheDemoDrivesToo) {
  const auto loaded = load_scene_from_string(
      std::string(kMinimal) + "[can]\nnodes = [1, 2]\nlost_tpdo_limit = 40\nheartbeat_timeout_ms = 500\n", "s.toml");
  ASSERT_TRUE(loaded.scene) << loaded.errors;
  EXPECT_FALSE(loaded.scene->can.drives);
  EXPECT_EQ(loaded.scene->can.timing.lost_tpdo_limit, 40u);
  EXPECT_EQ(loaded.scene->can.timing.heartbeat_timeout_ns, 500'000'000);
  EXPECT_EQ(loaded.scene->can.timing.drive_master_timeout_ms, 1000);
}

TEST(SceneCan, ADrivesFileIsReadRelativeToTheScene) {
  const std::string text =
      std::string(kMinimal) + "[can]\ninterface = \"can0\"\ndrives = \"../docs/examples/ur5_drives.toml\"\n";
  const auto loaded = load_scene_from_string(text, "scenes/s.toml", "scenes");
  ASSERT_TRUE(loaded.scene) << loaded.errors;
  ASSERT_TRUE(loaded.scene->can.drives);
  EXPECT_EQ(loaded.scene->can.drives->bus.nodes, 6u);
  EXPECT_EQ(loaded.scene->can.drives->bus.drives[1].scaling.sign, -1);
}

TEST(SceneCan, ARealBusWithoutTheArmsDrivesAndOtherMistakesAreNamed) {
  const auto no_drives = load_scene_from_string(std::string(kMinimal) + "[can]\ninterface = \"can0\"\n", "s.toml");
  EXPECT_FALSE(no_drives.scene);
  EXPECT_NE(no_drives.errors.find("s.toml:17: can.interface: \"can0\" is a real bus"), std::string::npos)
      << no_drives.errors;
  const auto both = load_scene_from_string(
      std::string(kMinimal) + "[can]\nnodes = [1]\n[[can.drive]]\nnode = 1\ncounts_per_rad = 1e5\nspeed = 1\n",
      "s.toml");
  EXPECT_FALSE(both.scene);
  EXPECT_NE(both.errors.find("can.nodes: give nodes or the drives"), std::string::npos) << both.errors;
  EXPECT_NE(both.errors.find("s.toml:21: can.drive[0].speed: unknown key"), std::string::npos) << both.errors;
  const auto big = load_scene_from_string(std::string(kMinimal) + "[can]\nnodes = [200]\n", "s.toml");
  EXPECT_NE(big.errors.find("can.nodes: expected node ids 1..127, got 200\n"), std::string::npos) << big.errors;
  const auto empty = load_scene_from_string(std::string(kMinimal) + "[can]\nnodes = []\n", "s.toml");
  EXPECT_NE(empty.errors.find("can.nodes: expected at least one node id"), std::string::npos) << empty.errors;
  const auto bad_file = load_scene_from_string(std::string(kMinimal) + "[can]\ndrives = \"missing.toml\"\n", "s.toml");
  EXPECT_NE(bad_file.errors.find("s.toml:17: can.drives: "), std::string::npos) << bad_file.errors;
  EXPECT_NE(bad_file.errors.find("missing.toml"), std::string::npos) << bad_file.errors;
}

}  // namespace
