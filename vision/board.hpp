// Multi-marker boards: several square markers of one family rigidly fixed to one body (as ARToolKit multi-marker
// configurations and cv::aruco boards), and the board's pose from every visible marker at once.
//
// Board frame: whatever the board file chose; each marker's pose on the board is T_board_marker (the marker frame as
// pose_ippe.hpp: origin at the black square's centre, x right, y up, z out of the printed face). Lengths in metres,
// reprojection errors in pixels (with the camera's distortion).
//
// Model / per-frame split: `Board` is built at start-up (board_file.hpp loads it from TOML, or add_board_marker);
// estimate_board_pose is the per-frame free function: fixed caps (limits::kMaxBoardMarkers), no heap, no exceptions,
// bounded work (at most 2 N IPPE hypotheses scored over N markers, then at most N fits of `iterations` steps).
#pragma once

#include <array>
#include <span>

#include "base/camera.hpp"
#include "base/pose.hpp"
#include "base/static_vector.hpp"
#include "base/status.hpp"
#include "vision/detector.hpp"
#include "vision/families.hpp"
#include "vision/limits.hpp"

namespace arkin::vision {

struct BoardMarker {
  int id = 0;
  double side_m = 0.0;  // black square's side
  Pose3 T_board_marker;
  std::array<Eigen::Vector3d, 4> corners_board{};  // TL, TR, BR, BL of the black square, board frame (metres)
};

struct Board {
  const MarkerFamily* family = nullptr;
  StaticVector<BoardMarker, limits::kMaxBoardMarkers> markers;

  // nullptr when `id` is not on the board.
  [[nodiscard]] const BoardMarker* find(int id) const noexcept;
};

// Adds one marker (computes its corners). kInvalidArgument: side not positive, id out of the family's range or
// already on the board; kCapacityExceeded: the board is full.
Status add_board_marker(Board& board, int id, double side_m, const Pose3& T_board_marker) noexcept;

struct BoardPoseParams {
  int iterations = 10;                  // Gauss-Newton steps per fit
  double max_marker_residual_px = 2.0;  // after a fit, the worst marker above this RMS is rejected and the rest refit
  double hypothesis_inlier_px = 12.0;   // scoring the single-marker starts: residuals are truncated at this
};

struct BoardPose {
  // kOk; kNotFound: no board marker was detected, or none survived rejection; kCapacityExceeded: more board
  // detections than kMaxBoardMarkers (the first ones were used).
  Status status = Status(StatusCode::kNotFound, "no board marker detected");
  Pose3 T_cam_board;
  double rms_px = 0.0;  // over every corner of the used markers
  StaticVector<int, limits::kMaxBoardMarkers> used_ids;
  StaticVector<int, limits::kMaxBoardMarkers> rejected_ids;  // detected on the board, residual above the threshold
  int fits = 0;  // Gauss-Newton fits run (work counter: <= detections on the board)
  [[nodiscard]] bool ok() const noexcept { return status.is_ok(); }
};

// The board pose from `detections` (ids not on the board are ignored):
//   1. every detected board marker's two IPPE solutions give a board-pose hypothesis; each is scored over all the
//      detected board markers (per-marker RMS, truncated at hypothesis_inlier_px); the lowest score starts the fit
//      with the markers it explains;
//   2. one Gauss-Newton fit of T_cam_board over every corner of those markers; if the worst marker's RMS exceeds
//      max_marker_residual_px it is rejected and the rest refit, until all agree.
BoardPose estimate_board_pose(const Board& board, const CameraIntrinsics& camera, std::span<const Detection> detections,
                              const BoardPoseParams& params = {}) noexcept;

// RMS (pixels, with distortion) of one board marker's corners at T_cam_board against detected corners.
double board_marker_residual_px(const CameraIntrinsics& camera, const BoardMarker& marker, const Pose3& T_cam_board,
                                const std::array<Eigen::Vector2d, 4>& corners_px) noexcept;

}  // namespace arkin::vision
