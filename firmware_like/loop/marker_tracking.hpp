// Marker tracking between frames: the plausibility filters of interactive mode (docs/ARCHITECTURE.md §6).
//
// BaseTracker (marker 0, where the robot is mounted): a lost marker keeps its last pose for a hold time,
// then the base becomes invalid (the loop stops commanding the arm).
// SensorTracker (marker 1, the hand-held target): a pose that moved faster than a plausible hand is a
// jump (a mis-detection, a flipped pose) and is rejected; the last accepted pose is kept. If the marker
// stays at the new place for kReacquireFrames consecutive frames that agree with each other, the new
// place is accepted (the hand really moved while it was hidden). The speed test allows at most 100 ms of
// motion, however long the marker was away.
// Per-frame, no heap, O(1).
#pragma once

#include <cstdint>
#include <optional>

#include "base/pose.hpp"

namespace arkin::tracking {

enum class BaseState : std::uint8_t { kNeverSeen, kTracking, kHolding, kLost };
enum class SensorState : std::uint8_t { kNeverSeen, kTracking, kHeld, kJumpRejected };

const char* to_string(BaseState state) noexcept;
const char* to_string(SensorState state) noexcept;

class BaseTracker {
 public:
  explicit BaseTracker(std::int64_t hold_ns) noexcept : hold_ns_(hold_ns) {}
  // `measured`: T_cam_marker0 this frame, or nullopt when not detected.
  BaseState update(const std::optional<Pose3>& measured, std::int64_t now_ns) noexcept;
  [[nodiscard]] BaseState state() const noexcept { return state_; }
  // The pose to use; meaningful while state() is kTracking or kHolding.
  [[nodiscard]] const Pose3& pose() const noexcept { return pose_; }
  [[nodiscard]] bool usable() const noexcept { return state_ == BaseState::kTracking || state_ == BaseState::kHolding; }

 private:
  std::int64_t hold_ns_;
  BaseState state_ = BaseState::kNeverSeen;
  Pose3 pose_;
  std::int64_t last_seen_ns_ = 0;
};

struct SensorLimits {
  double max_speed_mps = 2.0;
  double max_rate_radps = 12.566;  // 720 deg/s
};

class SensorTracker {
 public:
  // 10 frames (1/6 s at 60 fps): longer than a burst of mis-detections, short for a hand that really moved.
  static constexpr int kReacquireFrames = 10;

  explicit SensorTracker(const SensorLimits& limits) noexcept : limits_(limits) {}
  // `measured`: the target pose this frame (any fixed frame, e.g. base), or nullopt when not detected.
  SensorState update(const std::optional<Pose3>& measured, std::int64_t now_ns) noexcept;
  [[nodiscard]] SensorState state() const noexcept { return state_; }
  [[nodiscard]] const Pose3& pose() const noexcept { return pose_; }
  [[nodiscard]] bool has_pose() const noexcept { return state_ != SensorState::kNeverSeen; }
  [[nodiscard]] std::uint64_t jumps_rejected() const noexcept { return jumps_rejected_; }

 private:
  [[nodiscard]] bool plausible(const Pose3& from, const Pose3& to, std::int64_t dt_ns) const noexcept;

  SensorLimits limits_;
  SensorState state_ = SensorState::kNeverSeen;
  Pose3 pose_;
  std::int64_t stamp_ns_ = 0;
  // Candidate new place after a rejected jump.
  Pose3 candidate_;
  std::int64_t candidate_ns_ = 0;
  int candidate_frames_ = 0;
  std::uint64_t jumps_rejected_ = 0;
};

}  // namespace arkin::tracking
