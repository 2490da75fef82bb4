// ARToolKit-style pattern markers: a black square whose border is a quarter of its side, with a grey picture
// (the pattern) filling the inner half, on a white quiet zone. The detector finds the square like any other
// marker (a 4-cell grid: border ring of 12 cells, the pattern in the inner 2 x 2), samples the inner half as a
// 16 x 16 grey grid and matches it by normalised cross-correlation against every pattern at 4 orientations.
// The confidence is that correlation: 1 = the same picture up to brightness and contrast.
//
// A PatternSet is built at start-up (pattern_file.hpp reads ARToolKit .patt files into it) and then only read:
// match_pattern never allocates. The set carries its own MarkerFamily ("patt", code_count = patterns), so it
// is used wherever a family is: make_detector, synthetic scenes, printed markers.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "base/status.hpp"
#include "vision/families.hpp"
#include "vision/limits.hpp"

namespace arkin::vision {

inline constexpr int kPatternSamples = limits::kPatternSide * limits::kPatternSide;
using PatternGrid = std::array<std::uint8_t, kPatternSamples>;  // row-major grey, 0 = black, 255 = white

// Index of grid square (row, col).
[[nodiscard]] constexpr std::size_t pattern_index(int row, int col) noexcept {
  return static_cast<std::size_t>(row) * limits::kPatternSide + static_cast<std::size_t>(col);
}

// The grid turned by a quarter turn clockwise as seen in the image: cell (r, c) <- cell (n-1-c, r), the rule of
// rotate_code_clockwise.
[[nodiscard]] PatternGrid rotate_pattern_clockwise(const PatternGrid& grid) noexcept;

// The grid and its turns: [k] is `upright` turned k quarter turns clockwise.
[[nodiscard]] std::array<PatternGrid, 4> clockwise_turns(const PatternGrid& upright) noexcept;

// Correlation of two zero-mean, unit-norm sample arrays (PatternSet::normalised_view): -1..1.
[[nodiscard]] float correlation(const float* a, const float* b) noexcept;

class PatternSet {
 public:
  PatternSet() noexcept;
  // The family points back at the set: a set stays where it was built.
  PatternSet(const PatternSet&) = delete;
  PatternSet& operator=(const PatternSet&) = delete;

  // Adds one pattern. views[k] is the pattern as the camera sees it when the marker is turned k quarter turns
  // clockwise (views[0] is the upright pattern, the one printed). Rejects a flat view (no contrast to match),
  // a pattern that correlates above 0.95 with one already in the set at any turn (it could never be told from
  // it), and a full set (limits::kMaxPatterns). `name` is kept, cut to 47 characters.
  Status add(const std::array<PatternGrid, 4>& views, std::string_view name) noexcept;
  // Adds one pattern given upright; the other views are its exact rotations.
  Status add_upright(const PatternGrid& upright, std::string_view name) noexcept;

  [[nodiscard]] int count() const noexcept { return count_; }
  [[nodiscard]] const MarkerFamily& family() const noexcept { return family_; }
  [[nodiscard]] const PatternGrid& upright(int id) const noexcept { return views_[slot(id, 0)]; }
  [[nodiscard]] const PatternGrid& view(int id, int quarter_turns) const noexcept {
    return views_[slot(id, quarter_turns)];
  }
  [[nodiscard]] const char* name(int id) const noexcept { return names_[static_cast<std::size_t>(id)].data(); }
  // Zero-mean, unit-norm samples of view(id, k), what match_pattern correlates with.
  [[nodiscard]] const float* normalised_view(int id, int quarter_turns) const noexcept {
    return normalised_[slot(id, quarter_turns)].data();
  }

 private:
  static constexpr std::size_t slot(int id, int quarter_turns) noexcept {
    return 4 * static_cast<std::size_t>(id) + static_cast<std::size_t>(quarter_turns);
  }

  MarkerFamily family_;
  int count_ = 0;
  std::array<PatternGrid, 4 * limits::kMaxPatterns> views_{};
  std::array<std::array<float, kPatternSamples>, 4 * limits::kMaxPatterns> normalised_{};
  std::array<std::array<char, 48>, limits::kMaxPatterns> names_{};
};

struct PatternMatch {
  int id = -1;              // -1: the samples are flat (no picture to match)
  int rotation = 0;         // quarter turns clockwise of the upright marker in the image
  double confidence = 0.0;  // normalised cross-correlation with the best view, -1..1
  double margin = 0.0;      // confidence minus the best of the other patterns (the confidence when there is one)
};

// The pattern and orientation that best explain `samples` (kPatternSamples grey values in the grid layout).
// Samples whose standard deviation is under 2 grey levels match nothing.
[[nodiscard]] PatternMatch match_pattern(const PatternSet& set, const float* samples) noexcept;

}  // namespace arkin::vision
