// The [pen] scene table (loading, clear errors) and writing the pen's results back into scene files (scene_edit).
#include <gtest/gtest.h>

#include <string>

#include "firmware_like/scene/scene.hpp"
#include "firmware_like/scene/scene_edit.hpp"

namespace arkin::pen {
namespace {

const char* kScene = R"(# a scene
mode = "replay"

[[markers]]
family = "tag36h11"
id = 0
size_m = 0.08
role = "world"

[[markers]]
family = "tag36h11"
id = 5
size_m = 0.04

# the flange, picked earlier
[[frames]]
name = "flange"
marker = 0
pose = { translation = [0.0, 0.0, 0.0] }

# a second frame
[[frames]]
name = "tool"
marker = 0

[robot]
model = "arm.toml"

[replay]
trajectory = "t.csv"
)";

TEST(PenScene, PenTableLoadsAndBadOnesGiveClearErrors) {
  std::string text = std::string(kScene) + "\n[pen]\nmarker = 5\ntip = [0.001, -0.12, -0.006]\n";
  const scene::LoadResult ok = scene::load_scene_from_string(text, "s.toml");
  ASSERT_TRUE(ok.scene) << ok.errors;
  ASSERT_TRUE(ok.scene->pen);
  EXPECT_EQ(ok.scene->pen->marker_id, 5);
  EXPECT_DOUBLE_EQ(ok.scene->pen->tip_m.y(), -0.12);
  const scene::LoadResult no_marker =
      scene::load_scene_from_string(std::string(kScene) + "\n[pen]\nmarker = 9\ntip = [0, 0, 0]\n", "s.toml");
  EXPECT_NE(no_marker.errors.find("s.toml:33: pen.marker: no [[markers]] entry has id 9"), std::string::npos)
      << no_marker.errors;
  const scene::LoadResult bad_tip =
      scene::load_scene_from_string(std::string(kScene) + "\n[pen]\nmarker = 5\ntip = [0, 0]\n", "s.toml");
  EXPECT_NE(bad_tip.errors.find("pen.tip: expected an array of 3 numbers"), std::string::npos) << bad_tip.errors;
}

TEST(PenScene, WritesThePenTableAndFramesBackKeepingTheRest) {
  scene::Pen pen;
  pen.marker_id = 5;
  pen.tip_m = Eigen::Vector3d(0.003, -0.12, -0.006);
  pen.pivot_rms_m = 0.0004;
  const scene::SceneEdit added = scene::set_pen_table(kScene, "s.toml", pen);
  ASSERT_TRUE(added.error.empty()) << added.error;
  EXPECT_NE(added.text.find("# the flange, picked earlier"), std::string::npos);
  pen.tip_m.x() = 0.004;
  const scene::SceneEdit replaced = scene::set_pen_table(added.text, "s.toml", pen);
  ASSERT_TRUE(replaced.error.empty()) << replaced.error;
  const scene::LoadResult load = scene::load_scene_from_string(replaced.text, "s.toml");
  ASSERT_TRUE(load.scene) << load.errors;
  EXPECT_DOUBLE_EQ(load.scene->pen->tip_m.x(), 0.004);
  EXPECT_EQ(replaced.text.find("[pen]"), replaced.text.rfind("[pen]"));  // one table, replaced in place

  scene::CommunicationFrame frame;
  frame.name = "flange";
  frame.marker_id = 0;
  frame.T_marker_frame = Pose3::from_axis_angle(Eigen::Vector3d::UnitZ(), 0.4, Eigen::Vector3d(0.09, 0.07, 0.02));
  const scene::SceneEdit framed = scene::set_frame(replaced.text, "s.toml", frame);
  ASSERT_TRUE(framed.error.empty()) << framed.error;
  const scene::LoadResult after = scene::load_scene_from_string(framed.text, "s.toml");
  ASSERT_TRUE(after.scene) << after.errors;
  ASSERT_EQ(after.scene->frames.size(), 2U);  // replaced by name, not added
  const scene::CommunicationFrame* f = after.scene->frame_named("flange");
  ASSERT_NE(f, nullptr);
  EXPECT_LT(translation_distance(f->T_marker_frame, frame.T_marker_frame), 1e-6);
  EXPECT_LT(rotation_angle_between(f->T_marker_frame.R, frame.T_marker_frame.R), 1e-6);
  EXPECT_NE(framed.text.find("# a second frame"), std::string::npos);  // the next table's comment stays
  EXPECT_NE(framed.text.find("# the flange, picked earlier"), std::string::npos);

  frame.name = "plate";
  const scene::SceneEdit appended = scene::set_frame(framed.text, "s.toml", frame);
  ASSERT_TRUE(appended.error.empty());
  EXPECT_EQ(scene::load_scene_from_string(appended.text, "s.toml").scene->frames.size(), 3U);

  // Edits that would break the scene, or that cannot be made safely, are refused.
  frame.marker_id = 42;
  EXPECT_NE(scene::set_frame(framed.text, "s.toml", frame).error.find("no [[markers]] entry has id 42"),
            std::string::npos);
  const std::string inline_pen = std::string("pen = { marker = 5, tip = [0, 0, 0] }\n") + kScene;
  EXPECT_NE(scene::set_pen_table(inline_pen, "s.toml", pen).error.find("edit it by hand"), std::string::npos);
  EXPECT_FALSE(scene::set_pen_table("[[markers]\n", "s.toml", pen).error.empty());
}

}  // namespace
}  // namespace arkin::pen
