// Placement of the overlay's text labels so that no two overlap, and none covers a panel.
//
// Labels are placed in the order they are offered (deterministic): each at the first free spot among fixed
// candidates around its anchor (beside it first, then on rings further out); a label that had to move away
// gets a leader line back to its anchor. Fixed capacity (kMaxLabels, plus kMaxBlocked panel areas); a label
// with no free spot or past the cap is not drawn and counted, never drawn over another. No heap.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <string_view>

#include "base/image_view.hpp"
#include "render/overlays.hpp"

namespace arkin::render {

inline constexpr std::size_t kMaxLabels = 96;
inline constexpr std::size_t kMaxBlocked = 16;

struct LabelBox {
  int x = 0, y = 0, width = 0, height = 0;  // pixels, the text's background box included
  [[nodiscard]] bool overlaps(const LabelBox& o) const noexcept {
    return x < o.x + o.width && o.x < x + width && y < o.y + o.height && o.y < y + height;
  }
};

struct PlacedLabel {
  bool placed = false;
  bool moved = false;  // away from beside its anchor: drawn with a leader line
  LabelBox box;
};

class LabelLayout {
 public:
  // Starts a frame of `width` x `height` pixels: no labels, no blocked areas.
  void reset(int width, int height) noexcept;
  // An area no label may cover (a panel already drawn). Returns false when kMaxBlocked is reached.
  bool block(const LabelBox& area) noexcept;
  // Finds a free spot for a `text_width` x `text_height` label near `anchor` (pixels) and reserves it.
  PlacedLabel place(Eigen::Vector2f anchor, int text_width, int text_height) noexcept;
  // Places and draws `text` (its colour and background from `style`), with a leader line when moved.
  PlacedLabel draw(ImageView<Rgb8> frame, Eigen::Vector2f anchor, std::string_view text,
                   const TextStyle& style) noexcept;

  [[nodiscard]] std::size_t placed() const noexcept { return labels_; }
  [[nodiscard]] std::size_t dropped() const noexcept { return dropped_; }
  [[nodiscard]] const LabelBox& label(std::size_t i) const noexcept { return boxes_[kMaxBlocked + i]; }

 private:
  [[nodiscard]] bool free(const LabelBox& box) const noexcept;
  // Blocked areas first, then labels: one array, one overlap loop.
  std::array<LabelBox, kMaxBlocked + kMaxLabels> boxes_{};
  std::size_t blocked_ = 0, labels_ = 0, dropped_ = 0;
  int width_ = 0, height_ = 0;
};

}  // namespace arkin::render
