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

// How far refine_quad got.
enum class Refinement : std::uint8_t {
  kRefined,  // every side refined, both passes
  kPartial,  // one or two sides (defocus, a steep view, the frame's edge) kept their traced line: corners ~1-2 px
  kFailed,   // three or more sides without edge points, or corners moved implausibly far: the quad is dropped
};

// Refines quad.corners in place (two passes). `cells` = black-square cells per side (n + 2). The search across
// side s is scaled by the cell size across it (its neighbouring sides' length / cells: a marker seen at a steep
// angle has thin cells one way and wide ones the other). A side that yields too few edge points keeps its
// traced line (degrades instead of dropping the quad); a pass whose corners move implausibly far is undone.
// A first pass whose corners move up to twice the plausible is checked by a second coarse pass from there instead
// of being dropped, and a single side without edge points is put through its ends found along its neighbours'
// border columns and checked the same way instead of keeping its traced line (`retraced`, when given, says that one
// of them was kept): a steep view's traced corner one or two thin cells off.
// `retrace` false: neither (such a first pass is dropped, such a side keeps its traced line).
Refinement refine_quad(ImageView<const Gray8> frame, int cells, QuadCandidate& quad, bool* retraced = nullptr,
                       bool retrace = true) noexcept;

}  // namespace arkin::vision
