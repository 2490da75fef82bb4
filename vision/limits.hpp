// Fixed capacities of the vision module, beyond the frame and per-frame caps in base/limits.hpp.
// Changing a number here resizes DetectorWorkspace / SyntheticWorkspace; nothing grows at run time. The frame-sized
// buffers of DetectorWorkspace follow the capacity it is built with.
#pragma once

#include <cstddef>

#include "base/limits.hpp"

namespace arkin::vision::limits {

using arkin::limits::kMaxComponents;  // components passing the size filter, traced as quad candidates
using arkin::limits::kMaxFrameHeight;
using arkin::limits::kMaxFramePixels;
using arkin::limits::kMaxFrameWidth;
using arkin::limits::kMaxMarkers;  // decoded markers reported per frame
using arkin::limits::kMaxQuads;    // quads that reach refinement + decoding per frame

using arkin::limits::kMaxFrameSide;
// Largest side a DetectorWorkspace may be built for (run and contour coordinates are 16-bit); the workspace's
// buffers are sized from its capacity at construction (DetectorWorkspace), not from these numbers.
inline constexpr int kMaxDetectSide = 16384;
// Adaptive-threshold tiles (tile side 4 px, the smallest the detector accepts).
inline constexpr int kMinTileSize = 4;
inline constexpr int kMaxTileSize = 32;
// Boundary points kept for one traced contour; a longer contour is not a marker candidate.
inline constexpr std::size_t kMaxContourPoints = 8192;
// Codes per family times 4 rotations (tag36h11 has the most: 587).
inline constexpr std::size_t kMaxFamilyCodes = 1024;
// ARToolKit-style pattern markers (pattern.hpp): patterns one family holds, and the side of the grid of grey
// samples each is matched at (ARToolKit's default resolution; finer .patt files are averaged down to it).
inline constexpr int kMaxPatterns = 16;
inline constexpr int kPatternSide = 16;
// Smallest frame the detector accepts (pixels per side).
inline constexpr int kMinFrameSide = 16;
// Markers one synthetic scene can hold (an 80-tag sheet: tests/vision/photo_scenes.hpp).
inline constexpr std::size_t kMaxSyntheticMarkers = 80;
// Clutter shapes one synthetic scene can hold.
inline constexpr std::size_t kMaxClutterShapes = 256;
// Markers on one multi-marker board (board.hpp); also the observations one board fit uses.
inline constexpr std::size_t kMaxBoardMarkers = 32;

}  // namespace arkin::vision::limits
