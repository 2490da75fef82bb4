#include "firmware_like/pen/frame_picking.hpp"

#include <algorithm>
#include <cmath>

namespace arkin::pen {

StillnessParams stillness_for_fps(double fps) noexcept {
  StillnessParams p;
  p.window = std::clamp(static_cast<int>(std::lround(0.5 * fps)), 3, static_cast<int>(kMaxStillWindow));
  p.max_outliers = p.window / 5;
  p.still_frames = std::max(1, static_cast<int>(std::lround(1.0 * fps)));
  return p;
}

StillPoint::StillPoint(const StillnessParams& params) noexcept : params_(params) {
  params_.window = std::clamp(params_.window, 3, static_cast<int>(kMaxStillWindow));
  params_.max_outliers = std::clamp(params_.max_outliers, 0, params_.window / 2);
  params_.still_frames = std::max(params_.still_frames, 1);
}

void StillPoint::reset() noexcept {
  count_ = head_ = still_run_ = 0;
  armed_ = true;
  sum_.setZero();
  summed_ = rejected_in_run_ = 0;
}

StillState StillPoint::push(const Eigen::Vector3d* tip) noexcept {
  const int w = params_.window;
  if (tip == nullptr || !tip->allFinite()) {  // not seen: the interval is broken, the window starts again
    count_ = head_ = still_run_ = 0;
    sum_.setZero();
    summed_ = rejected_in_run_ = 0;
    return StillState::kMoving;
  }
  ring_[static_cast<std::size_t>(head_)] = *tip;
  head_ = (head_ + 1) % w;
  count_ = std::min(count_ + 1, w);
  if (count_ < w) return StillState::kSettling;

  // Coordinate-wise median of the window (a fixed-size copy, partial sort per axis).
  std::array<double, kMaxStillWindow> axis{};
  Eigen::Vector3d median;
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < w; ++i) axis[static_cast<std::size_t>(i)] = ring_[static_cast<std::size_t>(i)](k);
    std::nth_element(axis.begin(), axis.begin() + w / 2, axis.begin() + w);
    median(k) = axis[static_cast<std::size_t>(w / 2)];
  }
  int inconsistent = 0;
  for (int i = 0; i < w; ++i) {
    inconsistent += (ring_[static_cast<std::size_t>(i)] - median).norm() > params_.still_radius_m ? 1 : 0;
  }
  const bool still = inconsistent <= params_.max_outliers;
  if (!still) {
    armed_ = true;  // the tip moved: the next rest gives the next point
    still_run_ = 0;
    sum_.setZero();
    summed_ = rejected_in_run_ = 0;
    return StillState::kMoving;
  }
  if (!armed_) return StillState::kSettling;
  // The newest sample enters the mean only when it agrees with the window.
  if ((*tip - median).norm() <= params_.still_radius_m) {
    sum_ += *tip;
    ++summed_;
  } else {
    ++rejected_in_run_;
  }
  if (++still_run_ < params_.still_frames || summed_ == 0) return StillState::kSettling;
  point_ = sum_ / summed_;
  samples_ = summed_;
  rejected_ = rejected_in_run_;
  armed_ = false;
  still_run_ = 0;
  sum_.setZero();
  summed_ = rejected_in_run_ = 0;
  return StillState::kPointReady;
}

int ThreePointPick::push(const Eigen::Vector3d* tip) noexcept {
  if (done() || still_.push(tip) != StillState::kPointReady) return -1;
  points_[static_cast<std::size_t>(picked_)] = still_.point();
  return picked_++;
}

PickedFrame frame_from_points(const Eigen::Vector3d& origin, const Eigen::Vector3d& on_x, const Eigen::Vector3d& in_xy,
                              const FrameFromPointsParams& params) noexcept {
  PickedFrame out;
  if (!origin.allFinite() || !on_x.allFinite() || !in_xy.allFinite()) {
    out.status = Status(StatusCode::kInvalidArgument, "a picked point is not finite");
    return out;
  }
  const Eigen::Vector3d vx = on_x - origin, vxy = in_xy - origin;
  if (vx.norm() < params.min_separation_m || vxy.norm() < params.min_separation_m ||
      (in_xy - on_x).norm() < params.min_separation_m) {
    out.status = Status(StatusCode::kInvalidArgument,
                        "picked points are too close together: keep the +x and xy-plane points at least "
                        "min_separation from the origin and from each other");
    return out;
  }
  const Eigen::Vector3d x = vx.normalized();
  const double cos_angle = std::abs(x.dot(vxy.normalized()));
  if (cos_angle > std::cos(params.min_angle_rad)) {
    out.status = Status(StatusCode::kInvalidArgument,
                        "picked points are (nearly) collinear: the xy-plane point must lie well off the x axis");
    return out;
  }
  const Eigen::Vector3d y = (vxy - vxy.dot(x) * x).normalized();
  const Eigen::Vector3d z = x.cross(y);
  if (params.expected_z.squaredNorm() > 0.0 && z.dot(params.expected_z) < 0.0) {
    out.status = Status(StatusCode::kInvalidArgument,
                        "wrong handedness: z = x cross y points against the expected +z; pick the xy-plane point "
                        "on the +y side of the x axis");
    return out;
  }
  out.T_ref_frame.R.col(0) = x;
  out.T_ref_frame.R.col(1) = y;
  out.T_ref_frame.R.col(2) = z;
  out.T_ref_frame.t = origin;
  out.status = Status::ok();
  return out;
}

}  // namespace arkin::pen
