#include "firmware_like/pen/pen_camera.hpp"

namespace arkin::pen {

PenObservation PenTracker::observe(const vision::Detections& detections) noexcept {
  PenObservation out;
  for (const vision::Detection& d : detections.markers) {
    const bool world = d.id == markers_.world_id && !out.world_seen;
    const bool pen = d.id == markers_.pen_id && !out.pen_seen;
    if (!world && !pen) continue;
    const double side = world ? markers_.world_side_m : markers_.pen_side_m;
    vision::SquarePoseSolutions solutions;
    if (!vision::solve_square_pose(camera_, d.corners, side, &solutions).is_ok()) continue;
    for (Pose3& T : solutions.T_cam_marker) T = vision::refine_square_pose(camera_, d.corners, side, T);
    if (world) {
      out.T_cam_world = solutions.best();
      out.world_seen = true;
    } else {
      out.T_cam_pen = history_.select(d.id, solutions);
      out.pen_seen = true;
    }
  }
  return out;
}

SyntheticPenCamera::SyntheticPenCamera(const CameraIntrinsics& camera, const vision::MarkerFamily& family,
                                       const PenMarkers& markers, const SyntheticNoise& noise)
    : camera_(camera),
      markers_(markers),
      detector_(std::make_unique<vision::Detector>()),
      detector_workspace_(std::make_unique<vision::DetectorWorkspace>()),
      synthetic_workspace_(std::make_unique<vision::SyntheticWorkspace>()),
      background_(std::make_unique<vision::SyntheticBackground>()),
      pixels_(static_cast<std::size_t>(camera.width) * static_cast<std::size_t>(camera.height)) {
  (void)vision::make_detector(family, vision::DetectorParams{}, detector_.get());
  scene_.camera = camera;
  scene_.family = &family;
  scene_.blur_sigma_px = noise.blur_sigma_px;
  scene_.noise_sigma = noise.noise_sigma;
  scene_.clutter_shapes = noise.clutter_shapes;
  scene_.clutter_seed = 0x5EED0001u;
  (void)vision::render_synthetic_background(scene_, *synthetic_workspace_, background_.get());
}

const vision::Detections& SyntheticPenCamera::capture(const Pose3& T_cam_world, const Pose3& T_cam_pen,
                                                      std::uint64_t sequence) noexcept {
  scene_.markers.clear();
  (void)scene_.markers.push_back({markers_.world_id, markers_.world_side_m, T_cam_world, 0});
  (void)scene_.markers.push_back({markers_.pen_id, markers_.pen_side_m, T_cam_pen, 0});
  scene_.seed = sequence;
  ImageView<Gray8> frame(pixels_.data(), camera_.width, camera_.height);
  (void)vision::render_synthetic(scene_, *synthetic_workspace_, *background_, frame, nullptr);
  return vision::detect(*detector_, *detector_workspace_, ImageView<const Gray8>(frame));
}

}  // namespace arkin::pen
