// Stage 3: quads. Traces the outer boundary of each candidate component (Moore-neighbour tracing, 8-connected,
// starting at the component's first pixel), fits four corners (farthest-point construction), and keeps the
// polygon when every boundary point lies near its side, it is convex, and its sides and angles are plausible.
// Corners land in workspace.quads, clockwise on screen. Returns kCapacityExceeded when kMaxQuads is reached or
// the per-frame contour budget runs out.
#pragma once

#include "vision/detector.hpp"

namespace arkin::vision {

Status fit_quads(const DetectorParams& params, DetectorWorkspace& ws, int width, int height,
                 WorkCounter& work) noexcept;

}  // namespace arkin::vision
