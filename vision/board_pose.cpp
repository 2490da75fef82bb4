#include <cmath>

#include "vision/board.hpp"
#include "vision/point_pose_refine.hpp"
#include "vision/pose_ippe.hpp"

namespace arkin::vision {
namespace {

// One detected board marker: which marker of the board, its detected corners, their normalised coordinates.
struct Observation {
  const BoardMarker* marker = nullptr;
  const Detection* detection = nullptr;
  std::array<Eigen::Vector2d, 4> normalized{};
  bool used = false;
};

using Observations = StaticVector<Observation, limits::kMaxBoardMarkers>;

// The fit over every corner of the used observations. Returns the number of markers fitted.
std::size_t fit(const Observations& obs, int iterations, Pose3* T_cam_board) noexcept {
  std::array<Eigen::Vector3d, 4 * limits::kMaxBoardMarkers> points;
  std::array<Eigen::Vector2d, 4 * limits::kMaxBoardMarkers> normalized;
  std::size_t n = 0, markers = 0;
  for (const Observation& o : obs) {
    if (!o.used) continue;
    for (int k = 0; k < 4; ++k) {
      points[n] = o.marker->corners_board[static_cast<std::size_t>(k)];
      normalized[n] = o.normalized[static_cast<std::size_t>(k)];
      ++n;
    }
    ++markers;
  }
  *T_cam_board = refine_pose_from_points(points.data(), normalized.data(), n, *T_cam_board, iterations);
  return markers;
}

}  // namespace

const BoardMarker* Board::find(int id) const noexcept {
  for (const BoardMarker& m : markers) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

Status add_board_marker(Board& board, int id, double side_m, const Pose3& T_board_marker) noexcept {
  if (!(side_m > 0.0) || !T_board_marker.is_finite()) {
    return {StatusCode::kInvalidArgument, "board marker: side must be positive and the pose finite"};
  }
  if (id < 0 || (board.family != nullptr && id >= board.family->code_count)) {
    return {StatusCode::kInvalidArgument, "board marker: id outside the family's range"};
  }
  if (board.find(id) != nullptr) {
    return {StatusCode::kInvalidArgument, "board marker: id already on the board"};
  }
  BoardMarker marker;
  marker.id = id;
  marker.side_m = side_m;
  marker.T_board_marker = T_board_marker;
  const double h = 0.5 * side_m;
  const Eigen::Vector3d square[4] = {{-h, h, 0.0}, {h, h, 0.0}, {h, -h, 0.0}, {-h, -h, 0.0}};
  for (std::size_t k = 0; k < 4; ++k) marker.corners_board[k] = T_board_marker * square[k];
  if (!board.markers.push_back(marker)) {
    return {StatusCode::kCapacityExceeded, "board marker: the board holds at most kMaxBoardMarkers markers"};
  }
  return Status::ok();
}

double board_marker_residual_px(const CameraIntrinsics& camera, const BoardMarker& marker, const Pose3& T_cam_board,
                                const std::array<Eigen::Vector2d, 4>& corners_px) noexcept {
  double e = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    const Eigen::Vector3d q = T_cam_board * marker.corners_board[k];
    if (!(q.z() > 0.0)) return 1e30;
    e += (project(camera, q) - corners_px[k]).squaredNorm();
  }
  return std::sqrt(e / 4.0);
}

BoardPose estimate_board_pose(const Board& board, const CameraIntrinsics& camera, std::span<const Detection> detections,
                              const BoardPoseParams& params) noexcept {
  BoardPose out;
  Observations obs;
  bool overflow = false;
  for (const Detection& d : detections) {
    const BoardMarker* marker = board.find(d.id);
    if (marker == nullptr) continue;
    Observation o;
    o.marker = marker;
    o.detection = &d;
    for (std::size_t k = 0; k < 4; ++k) o.normalized[k] = undistort_to_normalized(camera, d.corners[k]);
    if (!obs.push_back(o)) overflow = true;
  }
  if (obs.empty()) return out;

  // 1. Hypotheses from each marker's two IPPE solutions, scored with truncated residuals over all markers.
  const double cap = params.hypothesis_inlier_px;
  double best_score = 1e300;
  Pose3 best;
  for (const Observation& o : obs) {
    SquarePoseSolutions solutions;
    if (!solve_square_pose(camera, o.detection->corners, o.marker->side_m, &solutions).is_ok()) continue;
    for (const Pose3& T_cam_marker : solutions.T_cam_marker) {
      const Pose3 T_cam_board = T_cam_marker * o.marker->T_board_marker.inverse();
      double score = 0.0;
      for (const Observation& other : obs) {
        const double r = board_marker_residual_px(camera, *other.marker, T_cam_board, other.detection->corners);
        score += r < cap ? r * r : cap * cap;
      }
      if (score < best_score) {
        best_score = score;
        best = T_cam_board;
      }
    }
  }
  if (!(best_score < 1e300)) {
    out.status = Status(StatusCode::kNotFound, "no board marker gave a pose");
    return out;
  }
  std::size_t used = 0;
  for (Observation& o : obs) {
    o.used = board_marker_residual_px(camera, *o.marker, best, o.detection->corners) < cap;
    used += o.used ? 1 : 0;
  }

  // 2. Fit over every corner; reject the worst marker while it disagrees; refit. At most obs.size() fits.
  Pose3 T = best;
  while (used > 0) {
    fit(obs, params.iterations, &T);
    ++out.fits;
    Observation* worst = nullptr;
    double worst_r = -1.0;
    for (Observation& o : obs) {
      if (!o.used) continue;
      const double r = board_marker_residual_px(camera, *o.marker, T, o.detection->corners);
      if (r > worst_r) {
        worst_r = r;
        worst = &o;
      }
    }
    if (worst_r <= params.max_marker_residual_px) break;
    worst->used = false;
    --used;
  }
  if (used == 0) {
    out.status = Status(StatusCode::kNotFound, "every board marker was rejected as an outlier");
    for (const Observation& o : obs) (void)out.rejected_ids.push_back(o.marker->id);
    return out;
  }
  double sum_sq = 0.0;
  for (const Observation& o : obs) {
    if (o.used) {
      const double r = board_marker_residual_px(camera, *o.marker, T, o.detection->corners);
      sum_sq += r * r;
      (void)out.used_ids.push_back(o.marker->id);
    } else {
      (void)out.rejected_ids.push_back(o.marker->id);
    }
  }
  out.T_cam_board = T;
  out.rms_px = std::sqrt(sum_sq / static_cast<double>(used));
  out.status =
      overflow ? Status(StatusCode::kCapacityExceeded, "more board detections than kMaxBoardMarkers") : Status::ok();
  return out;
}

}  // namespace arkin::vision
