// Test frames that look like real photographs, one condition at a time (docs/VISION.md, "Photograph
// conditions"): 640 x 480, fx = fy = 600, 2-6 tags per frame over clutter, each condition with its own seeds; the
// steep sheet is a 1920 x 1080 photograph of an 80-tag sheet (use scene->camera for the frame size).
#pragma once

#include <cstdint>

#include "vision/synthetic.hpp"

namespace arkin::vision::photo {

enum class Condition : std::uint8_t {
  kDefocus,      // a defocus disc of 2-3.5 px radius, tags 40-120 px
  kMotion,       // motion blur of 4-9 px in any direction, tags 40-120 px
  kJpeg,         // JPEG quality 25-50 (8 x 8 blocks), blur 0.6, tags 24-90 px
  kUnevenLight,  // vignetting 0.4-0.7 and a light gradient of 0.3-0.6, tags 30-100 px
  kDarkNoise,    // dim (gain 0.3-0.45), noise 4 + 6-12 more at black, tags 30-100 px
  kSmallTags,    // tag36h11 at 16-24 px (2-3 px per cell), blur 0.7-1.0 px, dark clutter around
  kCutByFrame,   // tags 50-110 px whose centres lie near the frame's edge: many cut by it
  kSteepSheet,   // a sheet of 10 x 8 tags (40 mm, 50 mm pitch) at 1920 x 1080, fx 1500, tilted 60-80 deg,
                 // defocus disc 0.8-1.8 px: tags 100-120 px wide, 14-60 px tall
  kTinyTags,     // tag36h11 at 12-20 px (1.5-2.5 px per cell), blur 0.6-0.9 px, dark clutter around
  kCount,
};

inline const char* name(Condition c) {
  static const char* const names[] = {"defocus",    "motion",       "jpeg",        "uneven_light", "dark_noise",
                                      "small_tags", "cut_by_frame", "steep_sheet", "tiny_tags"};
  return names[static_cast<int>(c)];
}

// Frames to use of a condition when `frames` are asked for: the steep sheet holds 80 tags in a frame of 6.75 x the
// pixels, so a third as many.
inline int frame_count(Condition c, int frames) {
  return c == Condition::kSteepSheet ? (frames + 2) / 3 : frames;
}

// A small deterministic generator for the scene layout (independent of the renderer's).
struct Lcg {
  std::uint64_t state;
  double uniform(double lo, double hi) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0);
  }
};

inline void make_photo_scene(Condition c, const MarkerFamily& family, int index, SyntheticScene* scene) {
  *scene = SyntheticScene{};
  scene->family = &family;
  Lcg rng{static_cast<std::uint64_t>(index) * 7919ULL + static_cast<std::uint64_t>(c) * 104729ULL + 3};
  scene->seed = static_cast<std::uint64_t>(index) * 31ULL + static_cast<std::uint64_t>(c) + 1;
  scene->clutter_shapes = 40;
  scene->blur_sigma_px = 0.5;
  scene->noise_sigma = 2.0;
  double side_lo = 40.0, side_hi = 120.0;
  switch (c) {
    case Condition::kDefocus:
      scene->blur_sigma_px = 0.0;
      scene->defocus_radius_px = rng.uniform(2.0, 3.5);
      break;
    case Condition::kMotion:
      scene->motion_blur_px = rng.uniform(4.0, 9.0);
      scene->motion_angle_rad = rng.uniform(0.0, 3.14159265358979);
      break;
    case Condition::kJpeg:
      scene->blur_sigma_px = 0.6;
      scene->jpeg_quality = static_cast<int>(rng.uniform(25.0, 50.0));
      side_lo = 24.0;
      side_hi = 90.0;
      break;
    case Condition::kUnevenLight:
      scene->vignetting = rng.uniform(0.4, 0.7);
      scene->light_gradient = rng.uniform(0.3, 0.6);
      scene->light_angle_rad = rng.uniform(0.0, 6.2831853);
      side_lo = 30.0;
      side_hi = 100.0;
      break;
    case Condition::kDarkNoise:
      scene->contrast_gain = rng.uniform(0.3, 0.45);
      scene->noise_sigma = 4.0;
      scene->dark_noise_sigma = rng.uniform(6.0, 12.0);
      side_lo = 30.0;
      side_hi = 100.0;
      break;
    case Condition::kSmallTags:
      scene->blur_sigma_px = rng.uniform(0.7, 1.0);
      scene->clutter_shapes = 120;
      side_lo = 16.0;
      side_hi = 24.0;
      break;
    case Condition::kTinyTags:
      scene->blur_sigma_px = rng.uniform(0.6, 0.9);
      scene->clutter_shapes = 120;
      side_lo = 12.0;
      side_hi = 20.0;
      break;
    case Condition::kCutByFrame:
    case Condition::kCount:
      side_lo = 50.0;
      side_hi = 110.0;
      break;
    case Condition::kSteepSheet: {
      // A DSLR photograph (downscaled to 1080p) of a printed sheet lying on a table, taken from the side: the sheet
      // tilted 60-80 deg about a nearly horizontal axis, focus on its middle row, the same defocus everywhere.
      scene->camera.width = 1920;
      scene->camera.height = 1080;
      scene->camera.fx = scene->camera.fy = 1500.0;
      scene->camera.cx = 959.5;
      scene->camera.cy = 539.5;
      scene->clutter_shapes = 10;
      scene->blur_sigma_px = 0.0;
      scene->defocus_radius_px = rng.uniform(0.8, 1.8);
      const double side_m = 0.04, pitch_m = 0.05;
      const Pose3 sheet = marker_pose_for_pixel(
          scene->camera, 959.5 + rng.uniform(-40.0, 40.0), 539.5 + rng.uniform(-40.0, 40.0), rng.uniform(100.0, 120.0),
          side_m, rng.uniform(-0.15, 0.15), rng.uniform(60.0, 80.0) * 3.14159265358979 / 180.0, rng.uniform(-0.2, 0.2));
      for (int row = 0; row < 8; ++row) {
        for (int col = 0; col < 10; ++col) {
          SyntheticMarker m;
          m.id = (index * 11 + row * 10 + col) % family.code_count;
          m.side_m = side_m;
          const Eigen::Vector3d offset((col - 4.5) * pitch_m, (3.5 - row) * pitch_m, 0.0);
          m.T_cam_marker = {sheet.R, sheet.t + sheet.R * offset};
          (void)scene->markers.push_back(m);
        }
      }
      return;
    }
  }
  const int count = c == Condition::kSmallTags || c == Condition::kTinyTags ? 6 : 3;
  for (int k = 0; k < count; ++k) {
    SyntheticMarker m;
    m.id = (index * 13 + k * 7) % family.code_count;
    const double side = rng.uniform(side_lo, side_hi);
    // Columns keep the tags apart; the cut-by-frame condition puts their centres within a side of an edge.
    double u = (k + 0.5) * 640.0 / count + rng.uniform(-0.15, 0.15) * 640.0 / count;
    double v = rng.uniform(0.25, 0.75) * 480.0;
    if (c == Condition::kCutByFrame) {
      const double edge = rng.uniform(-0.3, 0.6) * side;
      if (k == 0) u = edge;
      if (k == 1) v = 480.0 - edge;
      if (k == 2) u = 640.0 - edge;
    }
    m.T_cam_marker = marker_pose_for_pixel(scene->camera, u, v, side, 0.05, rng.uniform(0.0, 6.28),
                                           rng.uniform(0.0, 0.6), rng.uniform(0.0, 6.28));
    (void)scene->markers.push_back(m);
  }
}

}  // namespace arkin::vision::photo
