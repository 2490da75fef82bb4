// Multi-marker boards: the pose from every visible marker on synthetic frames with ground truth (all markers,
// half of them hidden, a misplaced marker rejected), bounded work and no heap, and board files with clear errors.
#include "vision/board.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "base/heap_guard.hpp"
#include "vision/board_file.hpp"
#include "vision/detector.hpp"
#include "vision/synthetic.hpp"

namespace arkin::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// 4 x 2 grid of 40 mm tag36h11 markers (ids 10..17) at a 60 mm pitch, board origin at the grid centre.
Board grid_board() {
  Board board;
  board.family = find_family("tag36h11");
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d t(-0.09 + 0.06 * c, 0.03 - 0.06 * r, 0.0);
      EXPECT_TRUE(add_board_marker(board, 10 + 4 * r + c, 0.04, Pose3::translation(t)).is_ok());
    }
  }
  return board;
}

class BoardTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(make_detector(*board.family, DetectorParams{}, detector.get()).is_ok());
    scene.family = board.family;
    scene.blur_sigma_px = 0.6;
    scene.noise_sigma = 2.0;
    scene.clutter_shapes = 20;
  }
  // Renders the board at T_cam_board with the markers for which `shown(index)` is true; `misplaced` moves one
  // marker on the board by T_marker_misplaced (a wrong placement the board file does not know about).
  template <typename Shown>
  const Detections& frame_of(const Pose3& T_cam_board, Shown shown, int moved_index = -1,
                             const Pose3& T_marker_misplaced = Pose3::identity()) {
    scene.markers.clear();
    for (std::size_t i = 0; i < board.markers.size(); ++i) {
      if (!shown(static_cast<int>(i))) continue;
      const BoardMarker& m = board.markers[i];
      Pose3 T_board_marker = m.T_board_marker;
      if (static_cast<int>(i) == moved_index) T_board_marker = T_board_marker * T_marker_misplaced;
      EXPECT_TRUE(scene.markers.push_back({m.id, m.side_m, T_cam_board * T_board_marker, 0}));
    }
    ++scene.seed;
    EXPECT_TRUE(render_synthetic(scene, *synth, {pixels.data(), 640, 480}, nullptr).is_ok());
    return detect(*detector, *ws, ImageView<const Gray8>(pixels.data(), 640, 480));
  }
  // The board at `truth` with the markers whose index bits are set in `hidden` left out, and its pose from the
  // rest: when solved, from the four shown markers only and within 1 mm. `where` labels the failures.
  BoardPose pose_with_hidden(const Pose3& truth, int hidden, const std::string& where) {
    const Detections& d = frame_of(truth, [&](int k) { return ((hidden >> k) & 1) == 0; });
    BoardPose p = estimate_board_pose(board, camera, {d.markers.begin(), d.markers.size()});
    if (p.ok()) {
      EXPECT_EQ(p.used_ids.size(), 4U) << where;
      for (int id : p.used_ids) EXPECT_EQ((hidden >> (id - 10)) & 1, 0) << "hidden marker " << id << " used";
      EXPECT_LT(translation_distance(p.T_cam_board, truth), 1e-3) << where;
    }
    return p;
  }
  static Pose3 board_pose(int i) {
    // The board seen from 0.45-0.6 m, tilted 15-45 degrees, rolled, across the image.
    const CameraIntrinsics cam;
    return marker_pose_for_pixel(cam, 260.0 + 25.0 * (i % 5), 200.0 + 20.0 * (i % 4), 240.0 + 10.0 * (i % 3), 0.22,
                                 0.4 * i, (15 + 6 * (i % 6)) * kDeg, 0.7 * i);
  }

  Board board = grid_board();
  CameraIntrinsics camera;
  SyntheticScene scene;
  std::unique_ptr<Detector> detector = std::make_unique<Detector>();
  std::unique_ptr<DetectorWorkspace> ws = std::make_unique<DetectorWorkspace>();
  std::unique_ptr<SyntheticWorkspace> synth = std::make_unique<SyntheticWorkspace>();
  std::vector<Gray8> pixels = std::vector<Gray8>(640 * 480);
};

TEST_F(BoardTest, AllMarkersGiveThePoseWithin1mmAnd03Degrees) {
  for (int i = 0; i < 8; ++i) {
    const Pose3 truth = board_pose(i);
    const Detections& d = frame_of(truth, [](int) { return true; });
    BoardPose p = estimate_board_pose(board, camera, {d.markers.begin(), d.markers.size()});
    ASSERT_TRUE(p.ok()) << i << ": " << p.status.message();
    EXPECT_EQ(p.used_ids.size(), 8U) << i;
    EXPECT_TRUE(p.rejected_ids.empty()) << i;
    EXPECT_LT(translation_distance(p.T_cam_board, truth), 1e-3) << i;
    EXPECT_LT(rotation_angle_between(p.T_cam_board.R, truth.R), 0.3 * kDeg) << i;
    EXPECT_LT(p.rms_px, 0.5) << i;
  }
}

TEST_F(BoardTest, HalfTheMarkersHiddenKeepsThePoseWithin1mmAnd03Degrees) {
  // Four ways of hiding half the board: one row, the left half, a checkerboard, the right half.
  const auto hidden_patterns = {0x0F, 0x33, 0x5A, 0xCC};
  int frames = 0;
  for (int pattern : hidden_patterns) {
    for (int i = 0; i < 4; ++i) {
      const Pose3 truth = board_pose(3 * i + pattern % 7);
      const std::string where = std::to_string(pattern) + " " + std::to_string(i);
      const BoardPose p = pose_with_hidden(truth, pattern, where);
      ASSERT_TRUE(p.ok()) << where;
      EXPECT_LT(rotation_angle_between(p.T_cam_board.R, truth.R), 0.3 * kDeg) << where;
      ++frames;
    }
  }
  EXPECT_EQ(frames, 16);
}

// One row alone is a 0.22 m x 0.04 m strip: the rotation about its long axis rests on the 40 mm marker height, so
// corner errors shared along a side count most. With the board square to the pixel grid (no roll) the sides along
// the tilt axis stay parallel to a pixel axis; the mid-level crossing alone (its error depends on the sub-pixel
// phase) gives 0.42 degrees here, the area estimate 0.06.
TEST_F(BoardTest, EitherRowAloneSquareToThePixelGridKeepsTheOrientation) {
  double worst_deg = 0.0;
  for (const int hidden_row : {0x0F, 0xF0}) {
    for (int i = 0; i < 6; ++i) {
      const Pose3 truth = marker_pose_for_pixel(camera, 300.0 + 7.3 * i, 220.0 + 5.1 * i, 250.0 + 10.0 * (i % 3), 0.22,
                                                0.0, (15 + 6 * i) * kDeg, (i % 2) * 0.5 * kPi);
      const std::string where = std::to_string(hidden_row) + " " + std::to_string(i);
      const BoardPose p = pose_with_hidden(truth, hidden_row, where);
      ASSERT_TRUE(p.ok()) << where;
      worst_deg = std::max(worst_deg, rotation_angle_between(p.T_cam_board.R, truth.R) / kDeg);
    }
  }
  EXPECT_LT(worst_deg, 0.15);
}

TEST_F(BoardTest, AMisplacedMarkerIsRejectedAndThePoseStaysAccurate) {
  for (int i = 0; i < 6; ++i) {
    const Pose3 truth = board_pose(i);
    const int moved = i % 8;
    // Glued 8 mm off its place (about 10 px at this distance), or turned a quarter turn on its place.
    const Pose3 misplaced = i % 2 == 0
                                ? Pose3::translation(Eigen::Vector3d(0.008, -0.003, 0.0))
                                : Pose3::from_axis_angle(Eigen::Vector3d::UnitZ(), kPi / 2, Eigen::Vector3d::Zero());
    const Detections& d = frame_of(
        truth, [](int) { return true; }, moved, misplaced);
    BoardPose p = estimate_board_pose(board, camera, {d.markers.begin(), d.markers.size()});
    ASSERT_TRUE(p.ok()) << i;
    ASSERT_EQ(p.rejected_ids.size(), 1U) << i;
    EXPECT_EQ(p.rejected_ids[0], board.markers[static_cast<std::size_t>(moved)].id) << i;
    EXPECT_EQ(p.used_ids.size(), 7U) << i;
    EXPECT_LT(translation_distance(p.T_cam_board, truth), 1e-3) << i;
    EXPECT_LT(rotation_angle_between(p.T_cam_board.R, truth.R), 0.3 * kDeg) << i;
    EXPECT_LE(p.fits, 8);  // bounded: at most one fit per detected board marker
  }
}

TEST_F(BoardTest, ForeignMarkersAreIgnoredAndNoBoardMarkerIsNotFound) {
  const Pose3 truth = board_pose(2);
  const Detections& d = frame_of(truth, [](int) { return true; });
  Board other;
  other.family = board.family;
  ASSERT_TRUE(add_board_marker(other, 3, 0.04, Pose3::identity()).is_ok());
  const BoardPose none = estimate_board_pose(other, camera, {d.markers.begin(), d.markers.size()});
  EXPECT_EQ(none.status.code(), StatusCode::kNotFound);
  EXPECT_TRUE(none.used_ids.empty());
  const BoardPose empty = estimate_board_pose(board, camera, {});
  EXPECT_EQ(empty.status.code(), StatusCode::kNotFound);
}

TEST_F(BoardTest, EstimateDoesNotAllocate) {
  const Detections& d = frame_of(
      board_pose(1), [](int k) { return k != 3; }, 5, Pose3::translation(Eigen::Vector3d(0.008, 0.0, 0.0)));
  heap_guard::Scope guard;
  const BoardPose p = estimate_board_pose(board, camera, {d.markers.begin(), d.markers.size()});
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_TRUE(p.ok());
  EXPECT_EQ(p.rejected_ids.size(), 1U);
}

TEST(BoardModel, AddMarkerChecksItsArguments) {
  Board board;
  board.family = find_family("aruco_4x4_50");
  ASSERT_NE(board.family, nullptr);
  EXPECT_TRUE(add_board_marker(board, 0, 0.03, Pose3::identity()).is_ok());
  EXPECT_EQ(add_board_marker(board, 0, 0.03, Pose3::identity()).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(add_board_marker(board, 50, 0.03, Pose3::identity()).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(add_board_marker(board, 1, 0.0, Pose3::identity()).code(), StatusCode::kInvalidArgument);
  for (int id = 1; id < static_cast<int>(limits::kMaxBoardMarkers); ++id) {
    ASSERT_TRUE(add_board_marker(board, id, 0.03, Pose3::identity()).is_ok());
  }
  EXPECT_EQ(add_board_marker(board, 40, 0.03, Pose3::identity()).code(), StatusCode::kCapacityExceeded);
  // Corners follow the marker's pose on the board: TL of a marker turned 90 degrees about z.
  Board turned;
  ASSERT_TRUE(
      add_board_marker(turned, 0, 0.02,
                       Pose3::from_axis_angle(Eigen::Vector3d::UnitZ(), kPi / 2, Eigen::Vector3d(0.1, 0.0, 0.0)))
          .is_ok());
  EXPECT_LT((turned.markers[0].corners_board[0] - Eigen::Vector3d(0.09, -0.01, 0.0)).norm(), 1e-12);
}

TEST(BoardFile, ReadsFamilyDefaultsAndPoses) {
  const BoardLoad load = load_board_from_string(R"(
family = "tag36h11"
side_m = 0.04
[[markers]]
id = 0
[[markers]]
id = 1
side_m = 0.03
pose = { translation = [0.06, 0.0, 0.0], rpy_deg = [0.0, 0.0, 90.0] }
[[markers]]
id = 2
pose = { translation = [0.0, 0.06, 0.0], quaternion = [1.0, 0.0, 0.0, 0.0] }
)",
                                                "board.toml");
  ASSERT_TRUE(load.board) << load.errors;
  const Board& b = *load.board;
  EXPECT_STREQ(b.family->name, "tag36h11");
  ASSERT_EQ(b.markers.size(), 3U);
  EXPECT_DOUBLE_EQ(b.markers[0].side_m, 0.04);
  EXPECT_DOUBLE_EQ(b.markers[1].side_m, 0.03);
  EXPECT_LT((b.markers[1].T_board_marker.t - Eigen::Vector3d(0.06, 0, 0)).norm(), 1e-15);
  EXPECT_LT(
      rotation_angle_between(b.markers[1].T_board_marker.R,
                             Pose3::from_axis_angle(Eigen::Vector3d::UnitZ(), kPi / 2, Eigen::Vector3d::Zero()).R),
      1e-12);
  EXPECT_NE(b.find(2), nullptr);
  EXPECT_EQ(b.find(3), nullptr);
}

TEST(BoardFile, BadFilesGiveFileLineKeyErrors) {
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"family = \"tag99\"\nside_m = 0.04\n[[markers]]\nid = 0\n",
       "board.toml:1: family: unknown family \"tag99\" (known: "},
      {"side_m = 0.04\n[[markers]]\nid = 0\n", "family"},
      {"family = \"tag36h11\"\nside_m = 0.04\n", "markers: expected at least one [[markers]] entry"},
      {"family = \"tag36h11\"\nside_m = 0.04\n[[markers]]\nid = 1\n[[markers]]\nid = 1\n",
       "board.toml:6: markers[1].id: marker id 1 is on the board twice"},
      {"family = \"aruco_4x4_50\"\nside_m = 0.04\n[[markers]]\nid = 50\n", "board.toml:4: markers[0].id: expected"},
      {"family = \"tag36h11\"\n[[markers]]\nid = 0\n", "markers[0].side_m"},
      {"family = \"tag36h11\"\nside_m = -1\n[[markers]]\nid = 0\n", "board.toml:2: side_m: expected"},
      {"family = \"tag36h11\"\nside_m = 0.04\n[[markers]]\nid = 0\nsize = 3\n",
       "board.toml:5: markers[0].size: unknown key"},
      {"family = \"tag36h11\"\nside_m = 0.04\n[[markers]]\nid = 0\npose = { quaternion = [2.0, 0.0, 0.0, 0.0] }\n",
       "markers[0].pose.quaternion: expected a unit quaternion"},
      {"family = \"tag36h11\"\nside_m = 0.04\n[[markers]\nid = 0\n", "board.toml:3"},
  };
  for (const Case& c : cases) {
    const BoardLoad load = load_board_from_string(c.text, "board.toml");
    EXPECT_FALSE(load.board) << c.text;
    EXPECT_NE(load.errors.find(c.expected), std::string::npos) << c.text << "\n got: " << load.errors;
  }
  // Every problem at once: both the duplicate and the bad side are reported.
  const BoardLoad many = load_board_from_string(
      "family = \"tag36h11\"\nside_m = 0.04\n[[markers]]\nid = 1\nside_m = 0\n[[markers]]\nid = 1\n", "b.toml");
  EXPECT_NE(many.errors.find("markers[0].side_m"), std::string::npos) << many.errors;
  EXPECT_NE(many.errors.find("markers[1].id: marker id 1 is on the board twice"), std::string::npos) << many.errors;
  EXPECT_NE(load_board_file("/nonexistent/board.toml").errors.find("/nonexistent/board.toml"), std::string::npos);
}

}  // namespace
}  // namespace arkin::vision
