#include "render/label_layout.hpp"

#include <cmath>

#include "render/line_drawing.hpp"

namespace arkin::render {

namespace {

// The text's background reaches one pixel beyond its glyphs (draw_text); one more keeps labels apart.
constexpr int kPad = 2;
// Candidate offsets around the anchor, as multiples of the label's size: beside the anchor first (right
// below, right above, left below, left above, below, above), then the same eight directions on rings further
// out. 6 near + 5 rings of 8 = 46 candidates, each checked against at most kMaxBlocked + kMaxLabels boxes.
constexpr int kRings = 5;
constexpr std::array<std::array<float, 2>, 8> kDirections = {
    {{1, 0.5f}, {1, -0.5f}, {-1, 0.5f}, {-1, -0.5f}, {0, 1}, {0, -1}, {1, 0}, {-1, 0}}};

}  // namespace

void LabelLayout::reset(int width, int height) noexcept {
  width_ = width;
  height_ = height;
  blocked_ = labels_ = dropped_ = 0;
}

bool LabelLayout::block(const LabelBox& area) noexcept {
  if (blocked_ == kMaxBlocked) return false;
  boxes_[blocked_++] = area;
  return true;
}

bool LabelLayout::free(const LabelBox& box) const noexcept {
  if (box.x < 0 || box.y < 0 || box.x + box.width > width_ || box.y + box.height > height_) return false;
  for (std::size_t i = 0; i < blocked_; ++i) {
    if (box.overlaps(boxes_[i])) return false;
  }
  for (std::size_t i = 0; i < labels_; ++i) {
    if (box.overlaps(boxes_[kMaxBlocked + i])) return false;
  }
  return true;
}

PlacedLabel LabelLayout::place(Eigen::Vector2f anchor, int text_width, int text_height) noexcept {
  PlacedLabel result;
  if (labels_ == kMaxLabels || !anchor.allFinite() || std::abs(anchor.x()) > 1e5f || std::abs(anchor.y()) > 1e5f ||
      text_width <= 0 || text_height <= 0) {
    ++dropped_;
    return result;
  }
  const int w = text_width + 2 * kPad, h = text_height + 2 * kPad;
  const auto ax = static_cast<int>(std::lround(anchor.x())), ay = static_cast<int>(std::lround(anchor.y()));
  constexpr int kGap = 4;
  auto candidate = [&](float dx, float dy, int ring) {
    // Beside the anchor (dx = +-1: right or left of it; 0: centred over it), dy in label heights; each ring
    // one label size further out.
    const int step_x = ring * (w + kGap), x = dx > 0   ? ax + kGap + step_x
                                              : dx < 0 ? ax - kGap - w - step_x
                                                       : ax - w / 2;
    const int y = ay - h / 2 + static_cast<int>(std::lround(dy * static_cast<float>((h + kGap) * (ring + 1))));
    return LabelBox{x, y, w, h};
  };
  for (int ring = 0; ring <= kRings && !result.placed; ++ring) {
    const std::size_t directions = ring == 0 ? 6 : kDirections.size();
    for (std::size_t d = 0; d < directions; ++d) {
      const LabelBox box = candidate(kDirections[d][0], kDirections[d][1], ring);
      if (free(box)) {
        result = {true, ring > 0, box};
        break;
      }
    }
  }
  if (!result.placed) {
    ++dropped_;
    return result;
  }
  boxes_[kMaxBlocked + labels_++] = result.box;
  return result;
}

PlacedLabel LabelLayout::draw(ImageView<Rgb8> frame, Eigen::Vector2f anchor, std::string_view text,
                              const TextStyle& style) noexcept {
  const int scale = style.scale < 1 ? 1 : style.scale;
  const PlacedLabel placed = place(anchor, text_width(text, scale), text_height(text, scale));
  if (!placed.placed) return placed;
  if (placed.moved) {
    // The leader line ends at the box's nearest point.
    const float nx = std::fmax(static_cast<float>(placed.box.x),
                               std::fmin(anchor.x(), static_cast<float>(placed.box.x + placed.box.width)));
    const float ny = std::fmax(static_cast<float>(placed.box.y),
                               std::fmin(anchor.y(), static_cast<float>(placed.box.y + placed.box.height)));
    draw_wide_line_aa(frame, anchor, Eigen::Vector2f(nx, ny), style.color, 1.0f, 0.8f);
  }
  draw_text(frame, placed.box.x + kPad, placed.box.y + kPad, text, style);
  return placed;
}

}  // namespace arkin::render
