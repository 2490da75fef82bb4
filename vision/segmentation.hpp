// Stage 2: segmentation of the dark mask. Dark runs per row, union-find over 8-connected runs (the root of a
// component is always its first run in raster order, so its first pixel starts the contour trace), bounding box
// and area per component, then the size / aspect / frame-border filter. Writes workspace.candidates (root run
// indices, raster order). Returns kCapacityExceeded when more than kMaxComponents candidates pass.
#pragma once

#include "vision/detector.hpp"

namespace arkin::vision {

Status segment_components(const DetectorParams& params, DetectorWorkspace& ws, int width, int height,
                          WorkCounter& work) noexcept;

}  // namespace arkin::vision
