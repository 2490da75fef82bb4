// Stage 1: tiled adaptive threshold. Min/max per tile, both dilated over the 3x3 tiles around, threshold at
// the mid-level; neighbourhoods with less than params.min_contrast are left clear (not dark).
// Writes workspace.dark ((w+2) x (h+2), 1 = dark, one-pixel clear frame). Integer arithmetic only.
#pragma once

#include "vision/detector.hpp"

namespace arkin::vision {

void adaptive_threshold(const DetectorParams& params, DetectorWorkspace& ws, ImageView<const Gray8> frame,
                        WorkCounter& work) noexcept;

}  // namespace arkin::vision
