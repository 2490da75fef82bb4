// Bilinear sampling of a Gray8 image at sub-pixel positions (pixel centres at integer coordinates).
// Positions outside the image are clamped to the border pixels.
#pragma once

#include <algorithm>
#include <cmath>

#include "base/image_view.hpp"

namespace arkin::vision {

inline float sample_bilinear(ImageView<const Gray8> image, double x, double y) noexcept {
  const double cx = std::clamp(x, 0.0, image.width() - 1.001), cy = std::clamp(y, 0.0, image.height() - 1.001);
  const int ix = static_cast<int>(cx), iy = static_cast<int>(cy);
  const float fx = static_cast<float>(cx - ix), fy = static_cast<float>(cy - iy);
  const Gray8* r0 = image.row(iy) + ix;
  const Gray8* r1 = r0 + image.stride();
  const float top = r0[0] + fx * (r0[1] - r0[0]);
  const float bottom = r1[0] + fx * (r1[1] - r1[0]);
  return top + fy * (bottom - top);
}

}  // namespace arkin::vision
