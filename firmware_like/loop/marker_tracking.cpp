#include "firmware_like/loop/marker_tracking.hpp"

namespace arkin::tracking {

const char* to_string(BaseState state) noexcept {
  switch (state) {
    case BaseState::kNeverSeen: return "never seen";
    case BaseState::kTracking: return "tracking";
    case BaseState::kHolding: return "holding last pose";
    case BaseState::kLost: return "lost";
  }
  return "?";
}

const char* to_string(SensorState state) noexcept {
  switch (state) {
    case SensorState::kNeverSeen: return "never seen";
    case SensorState::kTracking: return "tracking";
    case SensorState::kHeld: return "lost, holding";
    case SensorState::kJumpRejected: return "jump rejected";
  }
  return "?";
}

BaseState BaseTracker::update(const std::optional<Pose3>& measured, std::int64_t now_ns) noexcept {
  if (measured && measured->is_finite()) {
    pose_ = *measured;
    last_seen_ns_ = now_ns;
    state_ = BaseState::kTracking;
  } else if (state_ != BaseState::kNeverSeen) {
    state_ = (now_ns - last_seen_ns_ <= hold_ns_) ? BaseState::kHolding : BaseState::kLost;
  }
  return state_;
}

bool SensorTracker::plausible(const Pose3& from, const Pose3& to, std::int64_t dt_ns) const noexcept {
  // The time allowance is clamped to [1 ms, 100 ms]: after a longer gap the hand may be anywhere, and the
  // re-acquisition rule (consistent frames at the new place), not elapsed time, decides. Without the cap a
  // single outlier would pass once enough time had gone by.
  constexpr std::int64_t kMinNs = 1'000'000;
  constexpr std::int64_t kMaxNs = 100'000'000;
  const double dt = static_cast<double>(dt_ns < kMinNs ? kMinNs : (dt_ns > kMaxNs ? kMaxNs : dt_ns)) * 1e-9;
  return translation_distance(from, to) <= limits_.max_speed_mps * dt &&
         rotation_angle_between(from.R, to.R) <= limits_.max_rate_radps * dt;
}

SensorState SensorTracker::update(const std::optional<Pose3>& measured, std::int64_t now_ns) noexcept {
  if (!measured || !measured->is_finite()) {
    if (state_ != SensorState::kNeverSeen) {
      state_ = SensorState::kHeld;
    }
    return state_;
  }
  if (state_ == SensorState::kNeverSeen || plausible(pose_, *measured, now_ns - stamp_ns_)) {
    pose_ = *measured;
    stamp_ns_ = now_ns;
    candidate_frames_ = 0;
    state_ = SensorState::kTracking;
    return state_;
  }
  // A jump. Keep the old pose; count how long the new place holds still.
  ++jumps_rejected_;
  if (candidate_frames_ > 0 && plausible(candidate_, *measured, now_ns - candidate_ns_)) {
    ++candidate_frames_;
  } else {
    candidate_frames_ = 1;
  }
  candidate_ = *measured;
  candidate_ns_ = now_ns;
  if (candidate_frames_ >= kReacquireFrames) {
    pose_ = *measured;
    stamp_ns_ = now_ns;
    candidate_frames_ = 0;
    state_ = SensorState::kTracking;
    return state_;
  }
  state_ = SensorState::kJumpRejected;
  return state_;
}

}  // namespace arkin::tracking
