#include "firmware_like/synthetic/synthetic_camera.hpp"

#include <array>
#include <cmath>

namespace arkin::demo {

SyntheticCamera::SyntheticCamera(const SyntheticCameraConfig& config)
    : config_(config),
      workspace_(std::make_unique<vision::SyntheticWorkspace>()),
      background_(std::make_unique<vision::SyntheticBackground>()) {
  scene_.camera = config.camera;
  scene_.family = config.family;
  scene_.clutter_shapes = config.clutter_shapes;
  scene_.noise_sigma = config.noise_sigma;
  scene_.blur_sigma_px = config.blur_sigma_px;
  // The table does not move: its clutter is rendered (and blurred) once; each frame draws the markers over it
  // and adds fresh noise. A size the frames cannot hold leaves no background, and capture() says so.
  scene_.clutter_seed = kClutterSeed;
  (void)vision::render_synthetic_background(scene_, *workspace_, background_.get());
}

Status SyntheticCamera::capture(std::uint64_t sequence, hal::CameraFrame& frame, ScriptedFrame* script) noexcept {
  if (config_.family == nullptr || sequence == 0) {
    return Status(StatusCode::kInvalidArgument, "synthetic camera: no marker family or frame 0");
  }
  ScriptedFrame scripted = demo_script(seconds_of(sequence), config_.reach_m);
  scene_.markers.clear();
  if (config_.pen_id >= 0) {
    const pen::PenWorld& world = pen_world_;
    const double t = std::fmod(seconds_of(sequence), kPenCycleSeconds);
    scripted.T_cam_marker0 = world.T_cam_world;
    scripted.marker1_visible = false;
    if (t < pen::kPickSeconds) {
      (void)scene_.markers.push_back(
          {config_.pen_id, config_.pen_side_m, world.T_cam_world * pen::pick_script(world, t).T_world_pen, 0});
    }
  }
  if (scripted.marker0_visible || config_.pen_id >= 0) {
    (void)scene_.markers.push_back({config_.base_marker_id, config_.base_marker_side_m, scripted.T_cam_marker0, 0});
  }
  if (scripted.marker1_visible) {
    (void)scene_.markers.push_back({config_.sensor_marker_id, config_.sensor_marker_side_m, scripted.T_cam_marker1, 0});
  }
  scene_.seed = kClutterSeed + (sequence & 0xFFFFu);  // the noise changes every frame
  const int w = config_.camera.width, h = config_.camera.height;
  if (!frame.gray.reshape(w, h) || !frame.rgb.reshape(w, h)) {
    return Status(StatusCode::kCapacityExceeded, "synthetic camera: frame larger than the frame capacity");
  }
  if (const Status s = vision::render_synthetic(scene_, *workspace_, *background_, frame.gray.view(), nullptr); !s) {
    return s;
  }
  // A grey camera: the colour image is the grey one (a slight blue cast tells the two apart in the video).
  static constexpr std::array<Rgb8, 256> kTint = [] {
    std::array<Rgb8, 256> tint{};
    for (int v = 0; v < 256; ++v) {
      tint[v] = Rgb8{static_cast<std::uint8_t>(v - (v >> 4)), static_cast<std::uint8_t>(v - (v >> 5)),
                     static_cast<std::uint8_t>(v)};
    }
    return tint;
  }();
  for (int y = 0; y < h; ++y) {
    const Gray8* g = frame.gray.view().row(y);
    Rgb8* c = frame.rgb.view().row(y);
    for (int x = 0; x < w; ++x) c[x] = kTint[g[x]];
  }
  frame.sequence = sequence;
  if (script != nullptr) {
    *script = scripted;
  }
  return Status();
}

}  // namespace arkin::demo
