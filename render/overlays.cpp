#include "render/overlays.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "render/bitmap_font.hpp"
#include "render/line_drawing.hpp"

namespace arkin::render {

void fill_rect(ImageView<Rgb8> frame, int x, int y, int width, int height, Rgb8 color, float opacity) noexcept {
  const int x0 = std::max(x, 0), y0 = std::max(y, 0);
  const int x1 = std::min(x + width, frame.width()), y1 = std::min(y + height, frame.height());
  if (x0 >= x1 || !(opacity > 0.0f)) {
    return;
  }
  if (opacity >= 1.0f) {
    for (int yy = y0; yy < y1; ++yy) {
      std::fill(frame.row(yy) + x0, frame.row(yy) + x1, color);
    }
    return;
  }
  // Boxes behind text cover thousands of pixels a frame: blend in 8-bit fixed point, not per-pixel floats.
  const int a = static_cast<int>(opacity * 256.0f + 0.5f);  // NOLINT(bugprone-incorrect-roundings): 0 < opacity < 1
  const int cr = color.r * a, cg = color.g * a, cb = color.b * a, keep = 256 - a;
  for (int yy = y0; yy < y1; ++yy) {
    Rgb8* row = frame.row(yy);
    for (int xx = x0; xx < x1; ++xx) {
      Rgb8& p = row[xx];
      p = {static_cast<std::uint8_t>((p.r * keep + cr + 128) >> 8),
           static_cast<std::uint8_t>((p.g * keep + cg + 128) >> 8),
           static_cast<std::uint8_t>((p.b * keep + cb + 128) >> 8)};
    }
  }
}

int text_width(std::string_view text, int scale) noexcept {
  int widest = 0, current = 0;
  for (char c : text) {
    if (c == '\n') {
      current = 0;
      continue;
    }
    current += kGlyphAdvance * scale;
    widest = std::max(widest, current);
  }
  return widest > 0 ? widest - scale : 0;  // no spacing after the last glyph
}

int text_height(std::string_view text, int scale) noexcept {
  if (text.empty()) {
    return 0;
  }
  const int lines = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  return ((lines - 1) * kLineAdvance + kGlyphHeight) * scale;
}

int draw_text(ImageView<Rgb8> frame, int x, int y, std::string_view text, const TextStyle& style) noexcept {
  const int scale = std::clamp(style.scale, 1, 8);
  const int width = text_width(text, scale);
  if (style.background && width > 0) {
    fill_rect(frame, x - scale, y - scale, width + 2 * scale, text_height(text, scale) + 2 * scale,
              style.background_color, style.background_opacity);
  }
  int pen_x = x, pen_y = y;
  for (char c : text) {
    if (c == '\n') {
      pen_x = x;
      pen_y += kLineAdvance * scale;
      continue;
    }
    const Glyph& g = glyph(c);
    if (scale == 1 && pen_x >= 0 && pen_y >= 0 && pen_x + kGlyphWidth <= frame.width() &&
        pen_y + kGlyphHeight <= frame.height()) {
      // The usual case, a whole glyph on screen at size 1: its set bits straight into the rows, no clipping.
      for (int row = 0; row < kGlyphHeight; ++row) {
        Rgb8* out = frame.row(pen_y + row) + pen_x + (kGlyphWidth - 1);
        for (unsigned bits = g[static_cast<std::size_t>(row)] & ((1u << kGlyphWidth) - 1); bits != 0;
             bits &= bits - 1) {
          *(out - std::countr_zero(bits)) = style.color;
        }
      }
      pen_x += kGlyphAdvance;
      continue;
    }
    for (int row = 0; row < kGlyphHeight; ++row) {
      // Only the set bits of the row (bit kGlyphWidth - 1 is the leftmost column).
      for (unsigned bits = g[static_cast<std::size_t>(row)] & ((1u << kGlyphWidth) - 1); bits != 0; bits &= bits - 1) {
        const int col = kGlyphWidth - 1 - std::countr_zero(bits);
        const int px = pen_x + col * scale, py = pen_y + row * scale;
        if (scale == 1) {  // the usual size: one pixel, no rectangle set-up
          if (frame.contains(px, py)) {
            frame.at(px, py) = style.color;
          }
        } else {
          fill_rect(frame, px, py, scale, scale, style.color);
        }
      }
    }
    pen_x += kGlyphAdvance * scale;
  }
  return width;
}

bool draw_segment_3d(ImageView<Rgb8> frame, const RenderCamera& camera, const Eigen::Vector3d& a_cam,
                     const Eigen::Vector3d& b_cam, Rgb8 color, float width_px, float opacity) noexcept {
  Eigen::Vector3d a = a_cam, b = b_cam;
  if (!a.allFinite() || !b.allFinite()) {
    return false;
  }
  const double near = camera.near_m;
  if (a.z() < near && b.z() < near) {
    return false;
  }
  if (a.z() < near) {
    a = a + (b - a) * ((near - a.z()) / (b.z() - a.z()));
  } else if (b.z() < near) {
    b = b + (a - b) * ((near - b.z()) / (a.z() - b.z()));
  }
  // Straight in space is curved through a distorting lens: a few pieces are enough at overlay scale.
  const int pieces = camera.distorted ? 8 : 1;
  auto project = [&](const Eigen::Vector3d& p) {
    return project_vertex(camera, static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(std::max(p.z(), near)));
  };
  Eigen::Vector2f previous = project(a);
  for (int i = 1; i <= pieces; ++i) {
    const Eigen::Vector2f next = project(a + (b - a) * (static_cast<double>(i) / pieces));
    draw_wide_line_aa(frame, previous, next, color, width_px, opacity);
    previous = next;
  }
  return true;
}

void draw_axes(ImageView<Rgb8> frame, const RenderCamera& camera, const Pose3& T_cam_frame, double length_m,
               float width_px, std::string_view label) noexcept {
  static constexpr Rgb8 kAxisColor[3] = {{230, 40, 40}, {40, 210, 40}, {50, 90, 255}};
  static constexpr char kAxisName[3][2] = {"x", "y", "z"};
  const Eigen::Vector3d origin = T_cam_frame.t;
  TextStyle text;
  text.background_opacity = 0.35f;
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector3d tip = origin + T_cam_frame.R.col(axis) * length_m;
    if (draw_segment_3d(frame, camera, origin, tip, kAxisColor[axis], width_px) && tip.z() > camera.near_m) {
      const Eigen::Vector2f p =
          project_vertex(camera, static_cast<float>(tip.x()), static_cast<float>(tip.y()), static_cast<float>(tip.z()));
      if (std::isfinite(p.x()) && std::isfinite(p.y()) && std::abs(p.x()) < 1e5f && std::abs(p.y()) < 1e5f) {
        text.color = kAxisColor[axis];
        draw_text(frame, static_cast<int>(p.x()) + 3, static_cast<int>(p.y()) - 3, kAxisName[axis], text);
      }
    }
  }
  if (!label.empty() && origin.z() > camera.near_m) {
    const Eigen::Vector2f p = project_vertex(camera, static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                                             static_cast<float>(origin.z()));
    if (std::abs(p.x()) < 1e5f && std::abs(p.y()) < 1e5f) {
      text.color = {255, 255, 255};
      draw_text(frame, static_cast<int>(p.x()) + 4, static_cast<int>(p.y()) + 4, label, text);
    }
  }
}

void fill_triangle_2d(ImageView<Rgb8> frame, Eigen::Vector2f a, Eigen::Vector2f b, Eigen::Vector2f c, Rgb8 color,
                      float opacity) noexcept {
  if (!a.allFinite() || !b.allFinite() || !c.allFinite()) {
    return;
  }
  auto edge = [](const Eigen::Vector2f& p, const Eigen::Vector2f& q, float x, float y) {
    return (q.x() - p.x()) * (y - p.y()) - (q.y() - p.y()) * (x - p.x());
  };
  float area = edge(a, b, c.x(), c.y());
  if (area == 0.0f) {
    return;
  }
  if (area < 0) {
    std::swap(b, c);
  }
  const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x(), b.x(), c.x()}))));
  const int x1 = std::min(frame.width() - 1, static_cast<int>(std::floor(std::max({a.x(), b.x(), c.x()}))));
  const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y(), b.y(), c.y()}))));
  const int y1 = std::min(frame.height() - 1, static_cast<int>(std::floor(std::max({a.y(), b.y(), c.y()}))));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const float fx = static_cast<float>(x), fy = static_cast<float>(y);
      if (edge(a, b, fx, fy) >= 0 && edge(b, c, fx, fy) >= 0 && edge(c, a, fx, fy) >= 0) {
        blend_pixel(frame.at(x, y), color, opacity);
      }
    }
  }
}

bool draw_arrow(ImageView<Rgb8> frame, const RenderCamera& camera, const Eigen::Vector3d& origin_cam,
                const Eigen::Vector3d& value_cam, const ArrowStyle& style) noexcept {
  const double magnitude = value_cam.norm();
  if (!std::isfinite(magnitude) || !origin_cam.allFinite()) {
    return false;
  }
  const Eigen::Vector3d tip = origin_cam + value_cam * style.metres_per_unit;
  if (!draw_segment_3d(frame, camera, origin_cam, tip, style.color, style.width_px)) {
    return false;
  }
  if (tip.z() > camera.near_m && origin_cam.z() > camera.near_m) {
    const Eigen::Vector2f t =
        project_vertex(camera, static_cast<float>(tip.x()), static_cast<float>(tip.y()), static_cast<float>(tip.z()));
    const Eigen::Vector2f o = project_vertex(camera, static_cast<float>(origin_cam.x()),
                                             static_cast<float>(origin_cam.y()), static_cast<float>(origin_cam.z()));
    const Eigen::Vector2f d = t - o;
    const float len = d.norm();
    if (len > 1.0f && len < 1e5f) {
      const Eigen::Vector2f dir = d / len;
      const Eigen::Vector2f perp(-dir.y(), dir.x());
      const float head = std::min(style.head_px, 0.4f * len);
      const Eigen::Vector2f base = t - dir * head;
      fill_triangle_2d(frame, t, base + perp * (0.45f * head), base - perp * (0.45f * head), style.color);
    }
    if (style.label && std::abs(t.x()) < 1e5f && std::abs(t.y()) < 1e5f) {
      char text[64];
      std::snprintf(text, sizeof text, "%.*s %.3g %.*s", static_cast<int>(style.name.size()), style.name.data(),
                    magnitude, static_cast<int>(style.unit.size()), style.unit.data());
      TextStyle ts;
      ts.color = style.color;
      draw_text(frame, static_cast<int>(t.x()) + 5, static_cast<int>(t.y()) - 4,
                std::string_view(text[0] == ' ' ? text + 1 : text), ts);
    }
  }
  return true;
}

bool draw_bar(ImageView<Rgb8> frame, int x, int y, int width, int height, double value, double min, double max,
              std::string_view label, const BarStyle& style) noexcept {
  if (!(max > min) || width < 3 || height < 3) {
    return false;
  }
  TextStyle ts;
  ts.background = false;
  int bar_x = x;
  if (!label.empty()) {
    ts.background = true;
    bar_x += draw_text(frame, x, y + (height - kGlyphHeight) / 2, label, ts) + 6;
  }
  fill_rect(frame, bar_x, y, width, height, style.background, style.background_opacity);
  const bool inside = std::isfinite(value) && value >= min && value <= max;
  const double clamped = std::isfinite(value) ? std::clamp(value, min, max) : min;
  const double zero = std::clamp(0.0, min, max);
  const int inner = width - 2;
  auto to_px = [&](double v) { return bar_x + 1 + static_cast<int>(std::lround((v - min) / (max - min) * inner)); };
  const int a = to_px(std::min(zero, clamped)), b = to_px(std::max(zero, clamped));
  fill_rect(frame, a, y + 1, std::max(b - a, 1), height - 2, inside ? style.fill : style.over_limit);
  // Frame: four one-pixel edges.
  fill_rect(frame, bar_x, y, width, 1, style.frame_color);
  fill_rect(frame, bar_x, y + height - 1, width, 1, style.frame_color);
  fill_rect(frame, bar_x, y, 1, height, style.frame_color);
  fill_rect(frame, bar_x + width - 1, y, 1, height, style.frame_color);
  return true;
}

}  // namespace arkin::render
