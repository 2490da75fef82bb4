// The tracked pen seen by a camera: the world marker's and the pen marker's poses from one frame's detections, and
// the synthetic camera that renders the pen world (pen_script.hpp) for `arkin pen` and `arkin registration`.
//
// PenTracker::observe: IPPE + Gauss-Newton refinement of each of the two markers; the pen marker's two-fold IPPE
// ambiguity is resolved against its previous pose (vision::PoseHistory). Per frame, no heap.
// SyntheticPenCamera: allocates its workspaces once (constructor); capture() renders with vision/synthetic.hpp
// (clutter, blur, sensor noise; the noise seed is the frame number) and detects; no heap per frame.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "base/camera.hpp"
#include "base/pose.hpp"
#include "vision/detector.hpp"
#include "vision/pose_ippe.hpp"
#include "vision/synthetic.hpp"

namespace arkin::pen {

struct PenMarkers {
  int world_id = 0;
  double world_side_m = 0.08;
  int pen_id = 5;
  double pen_side_m = 0.04;
};

struct PenObservation {
  bool world_seen = false;
  bool pen_seen = false;
  Pose3 T_cam_world;
  Pose3 T_cam_pen;
  // The tip in world coordinates (both seen), given the tip offset in the pen marker frame.
  [[nodiscard]] Eigen::Vector3d tip_world(const Eigen::Vector3d& tip_pen) const noexcept {
    return T_cam_world.inverse() * (T_cam_pen * tip_pen);
  }
};

class PenTracker {
 public:
  PenTracker(const CameraIntrinsics& camera, const PenMarkers& markers) noexcept : camera_(camera), markers_(markers) {}
  PenObservation observe(const vision::Detections& detections) noexcept;

 private:
  CameraIntrinsics camera_;
  PenMarkers markers_;
  vision::PoseHistory history_;
};

struct SyntheticNoise {
  double blur_sigma_px = 0.6;
  double noise_sigma = 2.0;  // grey levels
  int clutter_shapes = 24;
};

class SyntheticPenCamera {
 public:
  // `family`: both markers' family. Start-up: allocates the detector and the workspaces.
  SyntheticPenCamera(const CameraIntrinsics& camera, const vision::MarkerFamily& family, const PenMarkers& markers,
                     const SyntheticNoise& noise = {});
  // Renders the world marker at T_cam_world and the pen at T_cam_pen over a table that stays put (frame
  // `sequence` seeds the noise), detects.
  const vision::Detections& capture(const Pose3& T_cam_world, const Pose3& T_cam_pen, std::uint64_t sequence) noexcept;
  [[nodiscard]] ImageView<const Gray8> image() const noexcept {
    return {pixels_.data(), camera_.width, camera_.height};
  }

 private:
  CameraIntrinsics camera_;
  PenMarkers markers_;
  vision::SyntheticScene scene_;
  std::unique_ptr<vision::Detector> detector_;
  std::unique_ptr<vision::DetectorWorkspace> detector_workspace_;
  std::unique_ptr<vision::SyntheticWorkspace> synthetic_workspace_;
  std::unique_ptr<vision::SyntheticBackground> background_;
  std::vector<Gray8> pixels_;
};

}  // namespace arkin::pen
