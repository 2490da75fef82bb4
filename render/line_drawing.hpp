// Anti-aliased lines drawn into an RGB frame in place (Xiaolin Wu's coverage weighting), in pixel
// coordinates (OpenCV convention: pixel centres at integers). Segments are clipped to the frame first,
// so the cost is bounded by the frame size whatever the endpoints. No heap.
#pragma once

#include <Eigen/Core>

#include "base/image_view.hpp"

namespace arkin::render {

// dst <- dst + (color - dst) * opacity, opacity in [0, 1].
inline void blend_pixel(Rgb8& dst, Rgb8 color, float opacity) noexcept {
  auto mix = [opacity](std::uint8_t d, std::uint8_t c) {
    const float v = static_cast<float>(d) + (static_cast<float>(c) - static_cast<float>(d)) * opacity;
    return static_cast<std::uint8_t>(v + 0.5f);
  };
  dst = {mix(dst.r, color.r), mix(dst.g, color.g), mix(dst.b, color.b)};
}

// A one-pixel anti-aliased line from a to b.
void draw_line_aa(ImageView<Rgb8> frame, Eigen::Vector2f a, Eigen::Vector2f b, Rgb8 color,
                  float opacity = 1.0f) noexcept;

// A line `width_px` wide (1..16): parallel anti-aliased strokes one pixel apart.
void draw_wide_line_aa(ImageView<Rgb8> frame, const Eigen::Vector2f& a, const Eigen::Vector2f& b, Rgb8 color,
                       float width_px, float opacity = 1.0f) noexcept;

}  // namespace arkin::render
