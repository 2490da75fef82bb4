#include "vision/families.hpp"

#include "vision/pattern.hpp"

namespace arkin::vision {

const MarkerFamily* find_family(std::string_view name) noexcept {
  for (int i = 0; i < kGeneratedFamilyCount; ++i) {
    if (name == kGeneratedFamilies[i].name) {
      return &kGeneratedFamilies[i];
    }
  }
  return nullptr;
}

int MarkerFamily::print_squares() const noexcept {
  return patterns != nullptr ? 2 * limits::kPatternSide : cells_per_side();
}

int MarkerFamily::printed_grey(int id, int row, int col) const noexcept {
  const int squares = print_squares(), border = squares / cells_per_side();
  if (row < border || col < border || row >= squares - border || col >= squares - border) return 0;
  if (patterns != nullptr) {
    return patterns->upright(id)[pattern_index(row - border, col - border)];
  }
  return white_cell(id, row - 1, col - 1) ? 255 : 0;
}

std::uint64_t rotate_code_clockwise(std::uint64_t code, int n) noexcept {
  std::uint64_t out = 0;
  const int nn = n * n;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const int src = (n - 1 - c) * n + r;
      if ((code >> (nn - 1 - src)) & 1U) {
        out |= std::uint64_t{1} << (nn - 1 - (r * n + c));
      }
    }
  }
  return out;
}

}  // namespace arkin::vision
