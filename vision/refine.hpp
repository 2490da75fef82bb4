// Stage 4: sub-pixel corners. For each side of a quad, points along the side are searched across it for the
// crossing of the mid-level between the black border (half a cell inside) and the white quiet zone (half a cell
// outside), on the grey image with bilinear interpolation; the second pass moves each point to where the grey
// integral of a window centred on that crossing splits into black and white parts (no dependence on where the
// edge falls between pixel centres). A total-least-squares line through those points per side; adjacent lines
// intersect at the refined corners. Symmetric optical blur leaves both estimates on the true edge, which is why
// this beats gradient peaks on blurred, low-contrast markers.
#pragma once

#include "vision/detector.hpp"

namespace arkin::vision {

// Refines quad.corners in place (two passes). `cells` = black-square cells per side (n + 2). Returns false when
// a side yields too few edge points or the corners move implausibly far (the quad is then dropped).
bool refine_quad(ImageView<const Gray8> frame, int cells, QuadCandidate& quad) noexcept;

}  // namespace arkin::vision
