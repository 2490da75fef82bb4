// The synthetic camera of the demo: the scripted hand (demo_script.hpp) seen through the scene's camera,
// rendered with vision/synthetic.hpp (markers over clutter, blur, sensor noise) into a CameraFrame.
// Deterministic: frame k shows the script at t = k / fps over a table that stays put, with noise seeded by k.
// Real-time safe: capture() never allocates (the workspace and the background are allocated and the background
// rendered once, with the camera).
#pragma once

#include <cstdint>
#include <memory>

#include "base/status.hpp"
#include "firmware_like/pen/pen_script.hpp"
#include "firmware_like/synthetic/demo_script.hpp"
#include "hal/camera/camera_frame.hpp"
#include "vision/synthetic.hpp"

namespace arkin::demo {

struct SyntheticCameraConfig {
  CameraIntrinsics camera;
  const vision::MarkerFamily* family = nullptr;  // both markers' family
  int base_marker_id = 0;
  double base_marker_side_m = 0.08;
  int sensor_marker_id = 1;
  double sensor_marker_side_m = 0.05;
  double reach_m = 0.5;  // the arm's reach: the script scales its paths to it
  double fps = 60.0;
  int clutter_shapes = 24;
  double noise_sigma = 2.0;
  double blur_sigma_px = 0.6;
  // The pen world instead of the hand (pen_id >= 0): marker 0 where the pen script's camera sees the table, the
  // pen's marker touching the three points of its flange frame in turn (firmware_like/pen/pen_script.hpp), the
  // script starting again every kPenCycleSeconds; no sensor marker.
  int pen_id = -1;
  double pen_side_m = 0.04;
};

// The pen world's cycle in the synthetic camera: the pick script, then the pen away for a moment.
inline constexpr double kPenCycleSeconds = 10.0;

class SyntheticCamera {
 public:
  explicit SyntheticCamera(const SyntheticCameraConfig& config);
  // Renders frame `sequence` (1, 2, ...) into frame.gray and frame.rgb; sets frame.sequence, leaves
  // capture_ns to the caller. `script` (optional) receives the script's ground truth for that frame.
  Status capture(std::uint64_t sequence, hal::CameraFrame& frame, ScriptedFrame* script = nullptr) noexcept;
  [[nodiscard]] const SyntheticCameraConfig& config() const noexcept { return config_; }
  [[nodiscard]] double seconds_of(std::uint64_t sequence) const noexcept {
    return static_cast<double>(sequence - 1) / config_.fps;
  }

 private:
  SyntheticCameraConfig config_;
  static constexpr std::uint64_t kClutterSeed = 0x5EED0000u;
  std::unique_ptr<vision::SyntheticWorkspace> workspace_;
  std::unique_ptr<vision::SyntheticBackground> background_;
  vision::SyntheticScene scene_;
  pen::PenWorld pen_world_ = pen::pen_world();
};

}  // namespace arkin::demo
