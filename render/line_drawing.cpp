#include "render/line_drawing.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace arkin::render {
namespace {

// Liang-Barsky: clips a..b to [x0, x1] x [y0, y1]; false when nothing is left.
// In double: endpoints far outside the frame (1e9 px) must still clip to the exact pixel.
bool clip_segment(Eigen::Vector2f& a_f, Eigen::Vector2f& b_f, double x0, double y0, double x1, double y1) noexcept {
  const Eigen::Vector2d a = a_f.cast<double>(), b = b_f.cast<double>();
  double t0 = 0.0, t1 = 1.0;
  const double dx = b.x() - a.x(), dy = b.y() - a.y();
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {a.x() - x0, x1 - a.x(), a.y() - y0, y1 - a.y()};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) {
        return false;
      }
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) {
      return false;
    }
  }
  a_f = (a + t0 * Eigen::Vector2d(dx, dy)).cast<float>();
  b_f = (a + t1 * Eigen::Vector2d(dx, dy)).cast<float>();
  return true;
}

void plot(ImageView<Rgb8> frame, int x, int y, Rgb8 color, float coverage) noexcept {
  if (frame.contains(x, y) && coverage > 0.0f) {
    blend_pixel(frame.at(x, y), color, std::min(coverage, 1.0f));
  }
}

}  // namespace

void draw_line_aa(ImageView<Rgb8> frame, Eigen::Vector2f a, Eigen::Vector2f b, Rgb8 color, float opacity) noexcept {
  if (frame.empty() || !a.allFinite() || !b.allFinite()) {
    return;
  }
  if (!clip_segment(a, b, -1.0, -1.0, frame.width(), frame.height())) {
    return;
  }
  opacity = std::clamp(opacity, 0.0f, 1.0f);
  float x0 = a.x(), y0 = a.y(), x1 = b.x(), y1 = b.y();
  const bool steep = std::abs(y1 - y0) > std::abs(x1 - x0);
  if (steep) {
    std::swap(x0, y0);
    std::swap(x1, y1);
  }
  if (x0 > x1) {
    std::swap(x0, x1);
    std::swap(y0, y1);
  }
  const float dx = x1 - x0;
  const float gradient = dx > 0.0f ? (y1 - y0) / dx : 0.0f;
  auto put = [&](int major, int minor, float coverage) {
    if (steep) {
      plot(frame, minor, major, color, coverage * opacity);
    } else {
      plot(frame, major, minor, color, coverage * opacity);
    }
  };
  // Pixel centres are at integers: the line covers columns round(x0) .. round(x1); the end columns are
  // weighted by how much of them the segment spans.
  const int first = static_cast<int>(std::lround(x0));
  const int last = static_cast<int>(std::lround(x1));
  for (int x = first; x <= last; ++x) {
    float span = 1.0f;
    if (first == last) {
      span = std::max(dx, 0.0f);
      span = std::min(span, 1.0f);
    } else if (x == first) {
      span = static_cast<float>(first) + 0.5f - x0;
    } else if (x == last) {
      span = x1 - (static_cast<float>(last) - 0.5f);
    }
    const float y = y0 + gradient * (static_cast<float>(x) - x0);
    const float fy = std::floor(y);
    const float frac = y - fy;
    put(x, static_cast<int>(fy), (1.0f - frac) * span);
    put(x, static_cast<int>(fy) + 1, frac * span);
  }
}

void draw_wide_line_aa(ImageView<Rgb8> frame, const Eigen::Vector2f& a, const Eigen::Vector2f& b, Rgb8 color,
                       float width_px, float opacity) noexcept {
  const Eigen::Vector2f d = b - a;
  const float len = d.norm();
  if (!(len > 0.0f)) {
    return;
  }
  const Eigen::Vector2f normal(-d.y() / len, d.x() / len);
  const int strokes = std::clamp(static_cast<int>(std::lround(width_px)), 1, 16);
  for (int i = 0; i < strokes; ++i) {
    const float offset = static_cast<float>(i) - 0.5f * static_cast<float>(strokes - 1);
    draw_line_aa(frame, a + offset * normal, b + offset * normal, color, opacity);
  }
}

}  // namespace arkin::render
