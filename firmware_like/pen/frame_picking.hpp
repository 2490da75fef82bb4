// Picking a communication frame with the tracked pen: three points in turn — the origin, a point on +x, a point in
// the xy-plane on the +y side — each the mean tip position over a still interval, then an orthonormal frame by
// Gram-Schmidt. Positions are tip positions in the reference frame (the world marker's), metres.
//
// StillPoint: per frame, push the tip position (or nothing when the pen was not seen). A sample is consistent when
// it lies within `still_radius_m` of the coordinate-wise median of the last `window` samples; the pen is still
// while at least `window - max_outliers` of them are consistent. After `still_frames` still frames in a row the point
// is the mean of the consistent samples of that interval (the outliers never enter the mean). Before the next point,
// the tip must first move (a window that is not still), so one rest gives one point. No heap, O(window) per frame.
//
// frame_from_points: x = (p_x - origin) normalised; y = the part of (p_xy - origin) orthogonal to x; z = x × y.
// Refused (status not ok, with a message): points closer than min_separation_m, the xy point within
// min_angle_rad of the x axis (collinear), or — when `expected_z` is non-zero — z pointing against it (the xy point
// was picked on the -y side: the frame's handedness relative to the surface is wrong).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>

#include "base/pose.hpp"
#include "base/status.hpp"

namespace arkin::pen {

inline constexpr std::size_t kMaxStillWindow = 64;

struct StillnessParams {
  int window = 15;                 // frames in the sliding window (<= kMaxStillWindow)
  double still_radius_m = 0.0015;  // consistent: within this of the window's median
  int max_outliers = 3;            // inconsistent samples a still window may hold
  int still_frames = 30;           // still frames in a row that make a point
};

// The defaults scaled to a frame rate: a 0.5 s window (a fifth of it may be outliers), 1 s of rest makes a point.
StillnessParams stillness_for_fps(double fps) noexcept;

enum class StillState { kMoving, kSettling, kPointReady };

class StillPoint {
 public:
  explicit StillPoint(const StillnessParams& params = {}) noexcept;
  // One frame: the tip position, or nullptr when the pen was not seen this frame (breaks a still interval).
  StillState push(const Eigen::Vector3d* tip) noexcept;
  // The last point (valid after push returned kPointReady) and how many samples it averages.
  [[nodiscard]] const Eigen::Vector3d& point() const noexcept { return point_; }
  [[nodiscard]] int samples() const noexcept { return samples_; }
  [[nodiscard]] int rejected() const noexcept { return rejected_; }
  [[nodiscard]] bool needs_motion() const noexcept { return !armed_; }
  // How far the current rest is towards a point, 0..1 (for on-screen guidance).
  [[nodiscard]] double progress() const noexcept {
    return params_.still_frames > 0 ? static_cast<double>(still_run_) / params_.still_frames : 0.0;
  }
  void reset() noexcept;

 private:
  StillnessParams params_;
  std::array<Eigen::Vector3d, kMaxStillWindow> ring_{};
  int count_ = 0, head_ = 0;
  int still_run_ = 0;
  bool armed_ = true;  // a point may be taken; false after a point until the tip moves
  Eigen::Vector3d sum_ = Eigen::Vector3d::Zero();
  int summed_ = 0, rejected_in_run_ = 0;
  Eigen::Vector3d point_ = Eigen::Vector3d::Zero();
  int samples_ = 0, rejected_ = 0;
};

// The three picks in turn (origin, +x, xy-plane): one StillPoint, its points taken in order.
class ThreePointPick {
 public:
  explicit ThreePointPick(const StillnessParams& params = {}) noexcept : still_(params) {}
  // One frame (nullptr: pen not seen). Returns the index of the point completed this frame, or -1.
  int push(const Eigen::Vector3d* tip) noexcept;
  [[nodiscard]] int picked() const noexcept { return picked_; }
  [[nodiscard]] bool done() const noexcept { return picked_ == 3; }
  [[nodiscard]] const std::array<Eigen::Vector3d, 3>& points() const noexcept { return points_; }
  [[nodiscard]] const StillPoint& still() const noexcept { return still_; }
  // A new pick: no points yet; the pen must first move off the last one (the stillness keeps that).
  void restart() noexcept { picked_ = 0; }

 private:
  StillPoint still_;
  std::array<Eigen::Vector3d, 3> points_{};
  int picked_ = 0;
};

struct FrameFromPointsParams {
  double min_separation_m = 0.02;                        // each pair of points at least this far apart
  double min_angle_rad = 0.26;                           // ~15 degrees between the x axis and the xy point
  Eigen::Vector3d expected_z = Eigen::Vector3d::Zero();  // reference frame; zero: no handedness check
};

struct PickedFrame {
  Status status = Status(StatusCode::kNotFound, "no frame");
  Pose3 T_ref_frame;  // the frame in the reference frame's coordinates
  [[nodiscard]] bool ok() const noexcept { return status.is_ok(); }
};

PickedFrame frame_from_points(const Eigen::Vector3d& origin, const Eigen::Vector3d& on_x, const Eigen::Vector3d& in_xy,
                              const FrameFromPointsParams& params = {}) noexcept;

}  // namespace arkin::pen
