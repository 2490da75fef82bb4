// Pose of a square marker from its four corners: IPPE (Collins & Bartoli, "Infinitesimal Plane-based Pose
// Estimation", IJCV 2014), both solutions with their reprojection errors and the ambiguity ratio, optional
// Gauss-Newton refinement, and temporal disambiguation against the previous frame.
//
// Marker frame as OpenCV's SOLVEPNP_IPPE_SQUARE / cv::aruco: origin at the square's centre, x right, y up, z out of
// the printed face toward the viewer; corners TL (-s/2, s/2, 0), TR (s/2, s/2, 0), BR (s/2, -s/2, 0),
// BL (-s/2, -s/2, 0). Corners in pixels (OpenCV convention), undistorted here with the camera's model.
// Lengths in metres, reprojection errors in pixels (RMS over the 4 corners). No heap, no exceptions.
#pragma once

#include <array>

#include "base/camera.hpp"
#include "base/pose.hpp"
#include "base/static_vector.hpp"
#include "base/status.hpp"
#include "vision/limits.hpp"

namespace arkin::vision {

struct SquarePoseSolutions {
  std::array<Pose3, 2> T_cam_marker;  // [0] has the lower reprojection error
  std::array<double, 2> reproj_err_px{};
  // reproj_err_px[0] / reproj_err_px[1], in [0, 1]: near 1 the two flips explain the corners equally well
  // (fronto-parallel or small markers), near 0 the best one is unambiguous.
  double ambiguity = 1.0;
  [[nodiscard]] const Pose3& best() const noexcept { return T_cam_marker[0]; }
};

// IPPE from four corners (TL, TR, BR, BL, pixels) of a square of side `side_m`. kInvalidArgument on a degenerate
// quad or non-finite input.
Status solve_square_pose(const CameraIntrinsics& camera, const std::array<Eigen::Vector2d, 4>& corners_px,
                         double side_m, SquarePoseSolutions* out) noexcept;

// Reprojection RMS (pixels, with distortion) of the square at `T_cam_marker` against `corners_px`.
double square_reprojection_error(const CameraIntrinsics& camera, const std::array<Eigen::Vector2d, 4>& corners_px,
                                 double side_m, const Pose3& T_cam_marker) noexcept;

// Gauss-Newton on the 6-DOF pose (fixed `iterations`), minimising the corners' error in undistorted normalised
// coordinates. Returns the refined pose (never worse than the input: the step is rejected if the error grows).
Pose3 refine_square_pose(const CameraIntrinsics& camera, const std::array<Eigen::Vector2d, 4>& corners_px,
                         double side_m, const Pose3& T_cam_marker, int iterations = 5) noexcept;

// Temporal disambiguation: when the frame is ambiguous (ambiguity >= threshold) and a previous pose exists, the
// solution whose rotation is closer to the previous one wins; otherwise the lower-error one. Returns 0 or 1.
int choose_consistent_solution(const SquarePoseSolutions& solutions, const Pose3* previous,
                               double ambiguity_threshold = 0.5) noexcept;

// Per-marker history for choose_consistent_solution (fixed capacity, keyed by marker id).
class PoseHistory {
 public:
  // The solution to use for marker `id` this frame; remembers it as that marker's previous pose.
  const Pose3& select(int id, const SquarePoseSolutions& solutions, double ambiguity_threshold = 0.5) noexcept;
  void clear() noexcept { entries_.clear(); }

 private:
  struct Entry {
    int id;
    Pose3 T_cam_marker;
  };
  StaticVector<Entry, limits::kMaxMarkers> entries_;
};

}  // namespace arkin::vision
