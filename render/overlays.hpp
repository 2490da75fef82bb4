// Overlays drawn into the RGB frame after the meshes: coordinate axes of frames (markers, base, end
// effector), 3-D arrows with heads and value labels (velocity, force, torque, joint reactions) at a
// stated scale, bitmap-font text, bars/gauges. 3-D inputs are in the camera frame (metres); 2-D inputs
// in pixels. Lines are anti-aliased and clipped (near plane in 3-D, frame in 2-D). No depth test, no heap.
#pragma once

#include <Eigen/Core>
#include <string_view>

#include "base/image_view.hpp"
#include "base/pose.hpp"
#include "render/render_camera.hpp"

namespace arkin::render {

struct TextStyle {
  Rgb8 color{255, 255, 255};
  int scale = 1;  // integer pixel magnification, 1..8
  bool background = true;
  Rgb8 background_color{0, 0, 0};
  float background_opacity = 0.55f;
};

// Top-left corner at (x, y) pixels; '\n' starts a new line. Returns the width drawn (pixels).
int draw_text(ImageView<Rgb8> frame, int x, int y, std::string_view text, const TextStyle& style = {}) noexcept;
// Width and height in pixels the text would take (widest line).
int text_width(std::string_view text, int scale = 1) noexcept;
int text_height(std::string_view text, int scale = 1) noexcept;

// A 3-D segment (camera frame, metres): clipped at the near plane, subdivided so lens distortion bends it
// like the image. Returns false when nothing was visible.
bool draw_segment_3d(ImageView<Rgb8> frame, const RenderCamera& camera, const Eigen::Vector3d& a_cam,
                     const Eigen::Vector3d& b_cam, Rgb8 color, float width_px = 1.0f, float opacity = 1.0f) noexcept;

// x red, y green, z blue, each `length_m` long, with the axis letters at the tips and an optional label
// at the origin.
void draw_axes(ImageView<Rgb8> frame, const RenderCamera& camera, const Pose3& T_cam_frame, double length_m,
               float width_px = 2.0f, std::string_view label = {}) noexcept;

struct ArrowStyle {
  Rgb8 color{255, 220, 0};
  float width_px = 2.0f;
  float head_px = 12.0f;          // head length on screen (shortened for short arrows)
  double metres_per_unit = 0.01;  // scale: drawn length = |value| * metres_per_unit
  std::string_view name = {};     // e.g. "F"
  std::string_view unit = {};     // e.g. "N"
  bool label = true;              // "F 12.3 N" at the tip
};

// An arrow from `origin_cam` along `value_cam` (a vector quantity in the camera frame, in `unit`s).
// Returns false when nothing was visible.
bool draw_arrow(ImageView<Rgb8> frame, const RenderCamera& camera, const Eigen::Vector3d& origin_cam,
                const Eigen::Vector3d& value_cam, const ArrowStyle& style = {}) noexcept;

// A filled 2-D triangle (pixels), alpha-blended, no depth.
void fill_triangle_2d(ImageView<Rgb8> frame, Eigen::Vector2f a, Eigen::Vector2f b, Eigen::Vector2f c, Rgb8 color,
                      float opacity = 1.0f) noexcept;
// A filled axis-aligned rectangle, clipped to the frame.
void fill_rect(ImageView<Rgb8> frame, int x, int y, int width, int height, Rgb8 color, float opacity = 1.0f) noexcept;

struct BarStyle {
  Rgb8 fill{60, 200, 255};
  Rgb8 frame_color{255, 255, 255};
  Rgb8 background{0, 0, 0};
  float background_opacity = 0.5f;
  Rgb8 over_limit{255, 60, 60};  // fill colour when the value leaves [min, max]
};
// A horizontal gauge: `value` within [min, max], filled from the zero point (or min when 0 is outside),
// with a label left of it ("q1 0.52 rad"). Returns false when min >= max.
bool draw_bar(ImageView<Rgb8> frame, int x, int y, int width, int height, double value, double min, double max,
              std::string_view label = {}, const BarStyle& style = {}) noexcept;

}  // namespace arkin::render
