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

// Whether four corners (clockwise on screen) can be a square seen through a camera whose focal length is at least
// 0.3 x the frame's longer side (a 120 degree field of view). Opposite sides of a projected square differ by the
// perspective of the marker's depth, a share of at most (longest side) / focal; more than that plus
// `corner_error_px` is printed text or clutter, not a marker. Adjacent sides may differ freely (steep views).
bool plausible_square_projection(const std::array<Eigen::Vector2d, 4>& corners, int frame_width, int frame_height,
                                 double corner_error_px) noexcept;

}  // namespace arkin::vision
