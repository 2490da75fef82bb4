// Synthetic camera frames with exact ground truth: markers at known 6-DOF poses seen through a pinhole camera
// (base/camera.hpp, with its distortion when set) over textured clutter, then contrast gain, Gaussian blur,
// optional motion blur, sensor noise and partial occlusion. Deterministic: the same scene and seed give the same
// pixels on every platform (own integer RNG, no libm randomness).
//
// Marker frame (as cv::aruco / OpenCV IPPE_SQUARE): origin at the centre of the black square, x right, y up,
// z out of the printed face toward the viewer; `side_m` is the black square's side. The printed marker has a
// one-cell white quiet zone around the black square. Corners are the black square's, in pixels with pixel
// centres at integer coordinates, ordered TL, TR, BR, BL of the upright marker.
//
// Photograph conditions (defocus disc, vignetting and uneven light, noise that grows in the dark, JPEG blocks)
// are applied in the order a camera would: optics (motion, Gaussian, defocus), light, gain, noise, then JPEG.
//
// Real-time safe: render_synthetic never allocates (the workspace holds the scratch image).
#pragma once

#include <array>
#include <cstdint>

#include "base/camera.hpp"
#include "base/image_view.hpp"
#include "base/pose.hpp"
#include "base/static_vector.hpp"
#include "base/status.hpp"
#include "vision/families.hpp"
#include "vision/limits.hpp"

namespace arkin::vision {

struct SyntheticMarker {
  int id = 0;
  double side_m = 0.05;
  Pose3 T_cam_marker;
  std::uint64_t flipped_bits = 0;  // payload cells printed inverted (families.hpp bit layout): bit-error tests
};

struct SyntheticScene {
  CameraIntrinsics camera;  // the frame is camera.width x camera.height
  const MarkerFamily* family = nullptr;
  StaticVector<SyntheticMarker, limits::kMaxSyntheticMarkers> markers;
  int clutter_shapes = 40;        // random rectangles, quads, discs, bars and checker patches behind the markers
  double contrast_gain = 1.0;     // scales every grey level about 128 (1 = full contrast, 0.25 = dim)
  double blur_sigma_px = 0.0;     // Gaussian optical blur, pixels (0 = none)
  double motion_blur_px = 0.0;    // length of a linear motion blur, pixels (0 = none)
  double motion_angle_rad = 0.0;  // direction of the motion blur in the image
  double noise_sigma = 0.0;       // additive Gaussian sensor noise, grey levels
  double occlusion = 0.0;         // fraction (0..0.5) of the first marker's square hidden by an occluder bar
  // What photographs add (all off by default; the benchmark sets above do not use them):
  double defocus_radius_px = 0.0;  // defocus: a disc (not a Gaussian) of this radius, pixels, up to 8
  double vignetting = 0.0;         // 0..1: the light falls by this share at the frame's corners (with r^2)
  double light_gradient = 0.0;     // 0..1: uneven light, falling by this share across the frame ...
  double light_angle_rad = 0.0;    // ... toward this direction in the image
  double dark_noise_sigma = 0.0;   // extra sensor noise at black (grey levels), falling linearly to 0 at white
  int jpeg_quality = 0;            // 0: none; 1..100: 8 x 8 DCT blocks quantised with the JPEG luminance table
  std::uint64_t seed = 1;          // noise and occluder (and the clutter, unless clutter_seed) are drawn from this
  // The background (texture and clutter) from its own seed, so that it stays put while `seed` changes the noise
  // frame by frame, as a camera over a still table sees it. 0: drawn from `seed` (the benchmark and test sets).
  std::uint64_t clutter_seed = 0;
};

struct MarkerTruth {
  int id = 0;
  std::array<Eigen::Vector2d, 4> corners{};  // TL, TR, BR, BL, pixels (with the camera's distortion)
  Pose3 T_cam_marker;
  double side_px = 0.0;   // mean projected side of the black square, pixels
  bool in_frame = false;  // the whole quiet zone lies inside the frame
  bool occluded = false;
};

using SyntheticTruth = StaticVector<MarkerTruth, limits::kMaxSyntheticMarkers>;

struct SyntheticWorkspace {
  std::uint16_t scratch[limits::kMaxFramePixels];  // blur intermediate
  std::uint8_t copy[limits::kMaxFramePixels];      // motion blur source
};

// Renders `scene` into `frame` (must be camera.width x camera.height, at most the frame capacity).
// `truth` (optional) receives one entry per scene marker.
Status render_synthetic(const SyntheticScene& scene, SyntheticWorkspace& workspace, ImageView<Gray8> frame,
                        SyntheticTruth* truth) noexcept;

// A background that stays put (the scene's clutter_seed != 0), rendered once for a run of frames: the texture
// and clutter, and the same through the scene's optics and light. render_synthetic over it then draws and blurs
// only around the markers and adds the noise, with the pixels render_synthetic(scene, ...) gives.
struct SyntheticBackground {
  std::uint8_t raw[limits::kMaxFramePixels];        // texture and clutter
  std::uint8_t processed[limits::kMaxFramePixels];  // ... through the optics and the light
  SyntheticScene scene;                             // what it was rendered for (its markers cleared)
  bool ready = false;
};

// Renders the background of `scene` (its camera, clutter_seed, clutter_shapes, optics and light).
Status render_synthetic_background(const SyntheticScene& scene, SyntheticWorkspace& workspace,
                                   SyntheticBackground* background) noexcept;

// render_synthetic(scene, workspace, frame, truth)'s pixels, over a background rendered for this scene's camera,
// clutter, optics and light (else kInvalidArgument). The work is the noise and the markers' surroundings only.
Status render_synthetic(const SyntheticScene& scene, SyntheticWorkspace& workspace,
                        const SyntheticBackground& background, ImageView<Gray8> frame, SyntheticTruth* truth) noexcept;

// The benchmark / test sets (640 x 480, fx = fy = 600):
//   kEasy:  1-4 markers, black-square side 50-200 px, tilt <= 40 deg, full contrast, blur sigma 0.5, noise 2.
//   kHard:  1-4 markers, side 18-58 px, tilt <= 40 deg, gain 0.25-0.55, blur sigma 0.8-2.0, noise sigma 8.
//   kEmpty: clutter only (80 shapes), gain 0.4-1.0, blur 0-1.5, noise 0-8.
enum class SceneSet { kEasy, kHard, kEmpty };
void make_scene(SceneSet set, const MarkerFamily& family, std::uint64_t seed, SyntheticScene* scene) noexcept;

// Pose of a marker whose centre appears at pixel (u, v), with in-plane rotation `roll` (rad, clockwise in the image)
// and `tilt` (rad) about the image-plane axis at angle `tilt_axis`, at the depth that makes the side ~side_px.
Pose3 marker_pose_for_pixel(const CameraIntrinsics& camera, double u, double v, double side_px, double side_m,
                            double roll, double tilt, double tilt_axis) noexcept;

}  // namespace arkin::vision
