#include "vision/families.hpp"

namespace arkin::vision {

const MarkerFamily* find_family(std::string_view name) noexcept {
  for (int i = 0; i < kGeneratedFamilyCount; ++i) {
    if (name == kGeneratedFamilies[i].name) {
      return &kGeneratedFamilies[i];
    }
  }
  return nullptr;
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
