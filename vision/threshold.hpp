// Stage 1: tiled adaptive threshold. Min/max per tile, both dilated over the 3x3 tiles around, threshold at
// the mid-level; neighbourhoods with less than params.min_contrast are left clear (not dark).
// Writes workspace.dark ((w+2) x (h+2), 1 = dark, one-pixel clear frame). Integer arithmetic only.
#pragma once

#include "vision/detector.hpp"

namespace arkin::vision {

void adaptive_threshold(const DetectorParams& params, DetectorWorkspace& ws, ImageView<const Gray8> frame,
                        WorkCounter& work) noexcept;

// Stage 0 (DetectorParams::decimate 2): the frame averaged over 2 x 2 pixels into workspace.decimated
// (w/2 x h/2, rounded down). Pixel (x, y) of it is centred on (2x + 0.5, 2y + 0.5) of the frame.
ImageView<const Gray8> decimate_2x(DetectorWorkspace& ws, ImageView<const Gray8> frame, WorkCounter& work) noexcept;

}  // namespace arkin::vision
